#pragma once
// Rupture of membrane bonds (the paper's criterion): after every step, a WLC-POW bond longer than
// `threshold` times its rest length breaks. It is removed from the WLC-POW term and, where present,
// from the viscous bonds; the time, step, particle ids, midpoint and length of each break are
// recorded (and checkpointed). With `stop` the plugin ends the run at the first break; otherwise
// the run continues with the broken network. Bending and area terms keep their triangles: rupture
// here is of the elastic network, not a change of the surface's topology. A threshold below l_max /
// l0 = 1 / x0 breaks a bond before the WLC singularity is reached.

#include "particles/membrane/membrane_viscous_bonds.h"
#include "particles/membrane/membrane_wlc_pow.h"
#include "particles/plugins/engine_plugin.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class MembraneRupture : public EnginePlugin
  {
  public:
    struct Parameters
    {
      double threshold = 2.0; ///< in units of the bond's rest length l0
      bool   stop      = false;

      /// Declares Rupture threshold (whether a break stops the run is the case's choice) in the
      /// current subsection (the scene's `Membrane`), with Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    struct Event
    {
      double          time = 0;
      std::uint64_t   step = 0;
      std::uint32_t   id_a = 0, id_b = 0;
      Eigen::Vector3d position = Eigen::Vector3d::Zero();
      double          length   = 0;
    };

    /// The terms must outlive the hook (the engine owns both).
    MembraneRupture(MembraneWlcPow       &wlc,
                    MembraneViscousBonds *viscous,
                    const Parameters     &parameters);

    std::string
    name() const override
    {
      return "membrane rupture";
    }
    void
    setup(PluginContext &context) override
    {
      end_of_step(context);
    }
    void
    end_of_step(PluginContext &context) override;

    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    const std::vector<Event> &
    events() const
    {
      return broken;
    }
    std::size_t
    count() const
    {
      return broken.size();
    }
    /// "bond 12-40 (length 1.71 > 1.58 = 2 l0) at (x, y, z), step 6138, t = 3.07" for the first
    /// break, so a failure says what broke, where and when; empty while nothing broke.
    std::string
    describe_first() const;
    /// The largest l / l0 over the intact bonds now (the run stops at the threshold).
    double
    max_stretch(const ParticleSystem &system, const Box &box, double time) const;
    /// Whether a break ends the run from now on (Parameters::stop at construction): a case can
    /// arm it for one phase (a relaxation that must not break the membrane) only.
    void
    set_stop(bool stop)
    {
      prm.stop = stop;
    }
    /// With `stop`, the first break ends the run (Engine::run, Engine::stop_requested).
    std::optional<std::string>
    stop_request() const override
    {
      if (prm.stop && !broken.empty())
        return "membrane ruptured: " + describe_first();
      return std::nullopt;
    }

  private:
    /// x_a - x_b of bond k (minimum image).
    Eigen::Vector3d
    bond_vector(const ParticleSystem &system, const Box &box, double time, std::size_t k) const;

    MembraneWlcPow       &wlc;
    MembraneViscousBonds *viscous;
    Parameters            prm;
    std::vector<Event>    broken;
  };
} // namespace cellmech::particles
