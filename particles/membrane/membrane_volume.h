#pragma once
// Volume conservation of a closed membrane: U = k_v (V - V0)^2 / (2 V0), V the enclosed volume
// sum_t (a x b) . c / 6 over the outward-oriented triangles (positions relative to one vertex, so
// the membrane may sit anywhere, also across a periodic boundary). V0: the initial volume, or
// given.

#include "particles/core/topology.h"
#include "particles/forces/force_term.h"
#include "particles/membrane/membrane_mesh.h"

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class MembraneVolume : public ForceTerm
  {
  public:
    struct Parameters
    {
      double kv            = 7.5e3; ///< Table 1
      double target_volume = 0;     ///< V0; 0: the initial volume

      /// Declares k_v in the current subsection (the scene's `Membrane`), with
      /// Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    MembraneVolume(const MembraneMesh   &mesh,
                   const ParticleSystem &system,
                   const Box            &box,
                   const Parameters     &parameters);

    std::string
    name() const override
    {
      return "membrane volume";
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
      reference.refresh(system);
    }

    double
    target_volume() const
    {
      return V0;
    }
    double
    volume(const ParticleSystem &system, const Box &box) const;

  private:
    Parameters  prm;
    Topology<3> triangles;
    Topology<1> reference; ///< the vertex positions are taken relative to
    double      V0 = 0;
  };
} // namespace cellmech::particles
