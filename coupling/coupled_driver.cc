#include "coupling/coupled_driver.h"

#include "particles/core/parameter_error.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <iostream>
#include <sstream>

namespace cellmech::coupling
{
  void
  CouplingParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    prm.enter_subsection("Coupling");
    HandshakeZone::declare_parameters(prm);
    TetherParameters::declare_parameters(prm);
    prm.declare_entry("Substeps",
                      "20",
                      Integer(1),
                      "[-] N_sub: particle steps per continuum window. The window should stay "
                      "below 0.05 of the shortest Prony time and the tool should move less than "
                      "0.1 edge lengths in it.");
    prm.declare_entry("Extrapolate targets",
                      "true",
                      Bool(),
                      "[-] Within a window the tether targets move on with the finite-element "
                      "velocity (true) or stay where the last window ended (false).");
    prm.declare_entry("Material weight floor",
                      "1e-3",
                      Double(0, 1),
                      "[-] Smallest weight of the finite-element material: inside the patch the "
                      "particles carry the load and the elements only keep the mesh well posed.");
    prm.leave_subsection();
  }

  void
  CouplingParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Coupling");
    zone.parse_parameters(prm);
    tether.parse_parameters(prm);
    substeps       = static_cast<unsigned int>(prm.get_integer("Substeps"));
    extrapolate    = prm.get_bool("Extrapolate targets");
    material_floor = prm.get_double("Material weight floor");
    prm.leave_subsection();
    if (!(material_floor > 0))
      throw particles::ParameterError("Coupling/Material weight floor",
                                      "must be positive (a zero weight leaves the elements "
                                      "inside the patch without stiffness)");
  }

  std::function<double(const continuum::Vec3 &)>
  material_weight(const HandshakeZone &zone, double floor)
  {
    return [zone, floor](const continuum::Vec3 &x) {
      return std::max(1 - zone.alpha(Eigen::Vector3d(x[0], x[1], x[2])), floor);
    };
  }

  std::vector<std::uint32_t>
  handshake_particles(const particles::ParticleSystem              &system,
                      const HandshakeZone                          &zone,
                      const std::function<bool(std::size_t index)> &take)
  {
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < system.size(); ++i)
      if ((!take || take(i)) &&
          zone.region(Eigen::Vector3d(system.x[i], system.y[i], system.z[i])) ==
              ZoneRegion::handshake)
        ids.push_back(system.id[i]);
    std::sort(ids.begin(), ids.end());
    return ids;
  }

  CoupledDriver::CoupledDriver(particles::Engine            &engine,
                               continuum::ViscoelasticSolid &solid,
                               HandshakeTether              &tether,
                               WindowLoadAverage            &average,
                               unsigned int                  substeps,
                               bool                          extrapolate)
      : engine(engine)
      , solid(solid)
      , tether(tether)
      , average(average)
      , substeps(substeps)
      , extrapolate(extrapolate)
      , timings(std::cout, dealii::TimerOutput::never, dealii::TimerOutput::wall_times)
  {
  }

  double
  CoupledDriver::window_length() const
  {
    return substeps * engine.time_step();
  }

  void
  CoupledDriver::refresh_targets()
  {
    dealii::TimerOutput::Scope scope(timings, "transfer");
    const auto                 values = solid.evaluate(tether.reference_points());
    tether.set_targets(values.displacement, values.velocity, solid.time(), extrapolate);
  }

  std::optional<std::string>
  CoupledDriver::advance_window()
  {
    average.reset();
    const double                 start = engine.system().time;
    particles::Engine::RunResult result;
    {
      dealii::TimerOutput::Scope scope(timings, "particles");
      result = engine.run(substeps);
    }
    const double elapsed = engine.system().time - start;
    {
      dealii::TimerOutput::Scope   scope(timings, "transfer");
      const Field3                 mean = average.mean();
      std::vector<continuum::Vec3> loads(tether.ids().size());
      for (std::size_t a = 0; a < loads.size(); ++a)
        loads[a] = {mean(static_cast<Eigen::Index>(a), 0),
                    mean(static_cast<Eigen::Index>(a), 1),
                    mean(static_cast<Eigen::Index>(a), 2)};
      solid.apply_point_forces(tether.reference_points(), loads);
    }
    tether_energy = average.mean_energy();
    if (elapsed > 0)
      {
        dealii::TimerOutput::Scope scope(timings, "continuum");
        solid.advance_window(elapsed);
      }
    refresh_targets();
    ++n_windows;
    return result.stop_reason;
  }
} // namespace cellmech::coupling
