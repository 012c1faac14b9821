#pragma once
// Area conservation of the membrane (Fedosov et al. 2010):
//   U = k_a (A - A0)^2 / (2 A0)  +  sum_j k_d (A_j - A0_j)^2 / (2 A0_j),
// A the total area, A_j the area of triangle j. The targets are either the initial areas of the
// mesh (stress-free) or a given total A0 shared equally by the triangles.

#include "particles/core/topology.h"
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
    /// Total area of the current state.
    double
    area(const ParticleSystem &system, const Box &box) const;

  private:
    Parameters          prm;
    Topology<3>         triangles;
    std::vector<double> A0_local;
    double              A0 = 0;
  };
} // namespace cellmech::particles
