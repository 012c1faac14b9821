#pragma once
// Area conservation of the membrane (Fedosov et al. 2010):
//   U = k_a (A - A0)^2 / (2 A0)  +  sum_j k_d (A_j - A0_j)^2 / (2 A0_j),
// A the total area, A_j the area of triangle j. The targets are either the initial areas of the
// mesh (stress-free) or a given total A0 shared equally by the triangles.
//
// With a weight field (particles/core/weight_field.h), w_j the field at the centroid of triangle j
// in the positions of set_weight_field(), the local part of triangle j is multiplied by w_j and the
// global part constrains the weighted area A_w = sum_j w_j A_j to the weighted target
// A0_w = sum_j w_j A0_j:
//   U = k_a (A_w - A0_w)^2 / (2 A0_w)  +  sum_j w_j k_d (A_j - A0_j)^2 / (2 A0_j).
// A uniform weight c then scales the whole energy (and its forces and virial) by c, and a region of
// weight 0 neither contributes area nor feels the constraint (the continuum holds it there). With
// every weight 0 (A0_w = 0) the global part is zero.

#include "particles/core/topology.h"
#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"
#include "particles/membrane/membrane_mesh.h"

#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class MembraneArea : public ForceTerm
  {
  public:
    struct Parameters
    {
      double ka          = 7.5e3; ///< global (Table 1)
      double kd          = 300;   ///< local (Table 1)
      double target_area = 0;     ///< A0; 0: the initial area, each triangle its own

      /// Declares k_a, k_d in the current subsection (the scene's `Membrane`), with
      /// Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    MembraneArea(const MembraneMesh   &mesh,
                 const ParticleSystem &system,
                 const Box            &box,
                 const Parameters     &parameters);

    std::string
    name() const override
    {
      return "membrane area";
    }
    const char *
    timer_section() const override
    {
      return "membrane";
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override;
    void
    on_reorder(const ParticleSystem &system) override
    {
      triangles.refresh(system);
    }

    double
    target_area() const
    {
      return A0;
    }
    /// Total area of the current state (unweighted, also with a weight field).
    double
    area(const ParticleSystem &system, const Box &box) const;

    /// Weigh every triangle by `field` at its centroid (energy blending) or at each of its
    /// corners (force blending: each corner's force times its weight; the weighted total area
    /// takes the corners' mean) in the current positions; the weights go into checkpoints (the
    /// only state of this term; set the blending before reading one).
    void
    set_weight_field(const WeightField    &field,
                     const ParticleSystem &system,
                     const Box            &box,
                     Blending              blending = Blending::energy);
    /// Per-triangle weights in mesh order, three a triangle under force blending; empty when
    /// unweighted (every weight 1).
    const std::vector<double> &
    weights() const
    {
      return triangle_weights;
    }
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      write_weights(file,
                    group + (blend == Blending::force ? "corner_weights" : "weights"),
                    triangle_weights);
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

  private:
    Parameters          prm;
    Topology<3>         triangles;
    std::vector<double> A0_local;
    double              A0 = 0;
    std::vector<double> triangle_weights; ///< empty: unweighted
    Blending            blend       = Blending::energy;
    double              A0_weighted = 0; ///< sum_j w_j A0_j (weighted only)

    /// w_j of the total area: the triangle's weight, or its corners' mean.
    double
    area_weight(std::size_t k) const
    {
      return blend == Blending::force ? (triangle_weights[3 * k] + triangle_weights[3 * k + 1] +
                                         triangle_weights[3 * k + 2]) /
                                            3
                                      : triangle_weights[k];
    }
    void
    sum_weighted_target();

    void
    compute_weighted(const ForceContext &context, ForceBuffer &forces) const;
  };
} // namespace cellmech::particles
