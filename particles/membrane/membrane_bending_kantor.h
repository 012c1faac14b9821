#pragma once
// Dihedral bending of the membrane (Kantor & Nelson 1987; paper eq 8):
//   U = k_b sum over edges [1 - cos(theta - theta0)],
// theta the angle between the outward normals of the two triangles of an edge. The scene may give
// k_b directly or a bending rigidity kappa, mapped by k_b = 2 kappa / sqrt(3) (Gompper & Kroll
// 1996, Fedosov et al. 2010: the mapping of a flat or cylindrical network). On a sphere of
// equilateral triangles theta = l / (sqrt(3) R) and the energy is 4 pi k_b / sqrt(3), i.e. 8 pi
// kappa / 3 with that mapping, not the Helfrich 8 pi kappa: see docs/membrane.md for the figures
// measured on our meshes. The spontaneous angle theta0 is one value for every edge or, stress-free,
// each edge's initial angle. With a weight field (particles/core/weight_field.h) each dihedral's
// energy, forces and virial are multiplied by the field's value at the midpoint of its shared edge.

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
  class MembraneBendingKantor : public ForceTerm
  {
  public:
    struct Parameters
    {
      double kb          = 1;
      double theta0      = 0;
      bool   stress_free = false; ///< each dihedral's initial angle is its theta0

      /// Declares Bending stiffness in the current subsection (the scene's `Membrane`), with
      /// Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    /// k_b of a continuum bending rigidity kappa.
    static double
    kb_of_kappa(double kappa)
    {
      return 2 * kappa / 1.7320508075688772;
    }

    MembraneBendingKantor(const MembraneMesh   &mesh,
                          const ParticleSystem &system,
                          const Box            &box,
                          const Parameters     &parameters);

    std::string
    name() const override
    {
      return "membrane bending kantor";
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
      quads.refresh(system);
    }

    /// Weigh every dihedral by `field` at the midpoint of its shared edge (b, c of (a, b, c, d);
    /// energy blending) or at each of its four corners (force blending) in the current
    /// positions; the weights go into checkpoints (the only state of this term; set the blending
    /// before reading one).
    void
    set_weight_field(const WeightField    &field,
                     const ParticleSystem &system,
                     const Box            &box,
                     Blending              blending = Blending::energy)
    {
      const std::array<std::size_t, 2> shared_edge = {{1, 2}};
      blend                                        = blending;
      quad_weights = blended_weights(field, quads, system, box, shared_edge, name(), blend);
    }
    /// Per-dihedral weights in mesh order, four a dihedral under force blending; empty when
    /// unweighted (every weight 1).
    const std::vector<double> &
    weights() const
    {
      return quad_weights;
    }
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      write_weights(
          file, group + (blend == Blending::force ? "corner_weights" : "weights"), quad_weights);
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override
    {
      quad_weights = read_blended_weights(
          file, group + "weights", group + "corner_weights", quads.size(), 4, blend);
    }

  private:
    Parameters          prm;
    Topology<4>         quads;
    std::vector<double> theta0;
    std::vector<double> quad_weights; ///< empty: unweighted
    Blending            blend = Blending::energy;
  };
} // namespace cellmech::particles
