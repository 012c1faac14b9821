#pragma once
// A Langevin thermostat on chosen species, F_i = -zeta v_i + sqrt(2 zeta kBT / dt) xi_i (LAMMPS
// "fix langevin"), used to damp a relaxation. Why the cell needs it: the DPD thermostat acts only
// on pairs inside their cutoff, and Table 2's actin-actin cutoff (0.25) equals the filament bead
// spacing, so a filament's own beads are almost undamped by it. The energy a cytoskeleton releases
// while its as-built ACP bonds shrink and its ACP-filament angles settle then heats it (kBT ~ 15
// measured in a 5000-vertex cell) until beads push through the membrane and tear it. The friction
// is zero outside the relaxation; the term then costs nothing. It acts on absolute velocities (not
// Galilean invariant): meant for a body at rest, not for a sheared sample.
#include "particles/forces/force_term.h"

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class LangevinThermostat : public ForceTerm
  {
  public:
    struct Parameters
    {
      double friction = 0; ///< zeta [mass/time]; 0 switches the term off
      double kBT      = 1;

      /// Declares `Friction` (zeta) in the current subsection; the protocol that uses the
      /// thermostat gives the default and says when it acts (`role`, the rest of the doc
      /// string). kBT comes from Pair DPD.
      static void
      declare_parameters(dealii::ParameterHandler &prm,
                         const std::string        &default_friction,
                         const std::string        &role);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    LangevinThermostat(std::vector<bool> acts_on_species, const Parameters &parameters);

    bool
    conserves_momentum() const override
    {
      return prm.friction == 0; // friction and noise against a fixed background
    }

    std::string
    name() const override
    {
      return "langevin thermostat";
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override;

    void
    set_friction(double friction);
    double
    friction() const
    {
      return prm.friction;
    }

  private:
    std::vector<bool> species_mask;
    Parameters        prm;
  };
} // namespace cellmech::particles
