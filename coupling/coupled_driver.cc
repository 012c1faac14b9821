#include "coupling/coupled_driver.h"

#include "particles/core/parameter_error.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <iostream>
#include <sstream>
#include <stdexcept>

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
    prm.declare_entry("Volume constraint",
                      "false",
                      Bool(),
                      "[-] The cell keeps its volume across both halves with the membrane's k_v: "
                      "the cap's part and the finite-element ball's, weighted by alpha and "
                      "1 - alpha, under one pressure (docs/coupling.md, Volume). Off by default: "
                      "with it the cap takes the volume the ball gives up and swells (docs). "
                      "false: the cap has no volume term and the ball only its bulk modulus.");
    prm.declare_entry("Area constraint",
                      "false",
                      Bool(),
                      "[-] The membrane keeps its total area across both halves with its global "
                      "k_a: the cap's triangles, weighted by alpha, and the finite-element ball's "
                      "surface, weighted by 1 - alpha, under one tension; the cap's triangles "
                      "keep their own areas with k_d and the ball's surface membrane gets the "
                      "area modulus 2 mu0 + k_d (docs/coupling.md, Volume and area). false: the "
                      "cap has no area term and the ball's surface membrane holds 2 mu0 + k_a + "
                      "k_d locally.");
    prm.declare_entry(
        "Blending",
        "energy",
        dealii::Patterns::Selection("energy|force"),
        "[-] How the weights enter (docs/coupling.md, Energy and force blending). energy: each "
        "interaction times alpha at its centre, each element's stress times 1 - alpha at its "
        "centre; a potential, with ghost forces where alpha varies. force: each particle's "
        "force from a bonded term times alpha at the particle, the elements' assembled nodal "
        "forces times 1 - alpha at the node (a nonsymmetric continuum matrix, solved by "
        "Amesos or GMRES); no ghost force in an affine state, no potential. The DPD pairs and "
        "the membrane's viscous bonds keep pairwise weights under both (fluctuation-"
        "dissipation pair by pair).");
    prm.declare_entry("Padding width",
                      "1",
                      Double(0),
                      "[length] Force blending only: the patch's particles reach this far "
                      "beyond the handshake shell with weight 0, their positions set from the "
                      "finite elements at every window, so that every particle of nonzero "
                      "weight keeps all its bonds, angles and dihedrals (two membrane edges and "
                      "two network bonds at least).");
    prm.declare_entry("Far membrane factor",
                      "1",
                      Double(0),
                      "[-] The shear and area moduli of the ball's surface membrane (the cell's "
                      "membrane where no particles carry it) over those the particle membrane's "
                      "mu0, k_a and k_d give it: 1 is the same material; other values are for "
                      "sensitivity studies of the coupled result to the far membrane "
                      "(docs/coupling.md, Patch radius, without noise). 0: no far membrane.");
    prm.declare_entry(
        "Patch friction",
        "0",
        Double(0),
        "[mass/time] Langevin friction zeta, with its noise at kBT, on the patch's particles "
        "after the relaxation (which has its own, Relaxation/Friction). The finite-element ball "
        "is quasi-static and the patch's particles carry all of the coupled cell's inertia: "
        "without it the patch of the indentation scenes rides the ball as a mass on a spring "
        "(a period of about 6 time units, its momentum undamped by the pair forces) and moves "
        "away from the probe (docs/coupling.md, The patch's own mode); 2, their setting, damps "
        "that mode about critically. Off by default: on a free ball (microinjection) it also "
        "drags the whole cell, which then ruptures at a third of the depth. 0: none.");
    prm.leave_subsection();
  }

  void
  CouplingParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Coupling");
    zone.parse_parameters(prm);
    tether.parse_parameters(prm);
    substeps          = static_cast<unsigned int>(prm.get_integer("Substeps"));
    extrapolate       = prm.get_bool("Extrapolate targets");
    material_floor    = prm.get_double("Material weight floor");
    volume_constraint = prm.get_bool("Volume constraint");
    area_constraint   = prm.get_bool("Area constraint");
    patch_friction    = prm.get_double("Patch friction");
    far_membrane      = prm.get_double("Far membrane factor");
    blending =
        prm.get("Blending") == "force" ? particles::Blending::force : particles::Blending::energy;
    padding_width = prm.get_double("Padding width");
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

  std::vector<std::uint32_t>
  padding_particles(const particles::ParticleSystem              &system,
                    const HandshakeZone                          &zone,
                    const double                                  width,
                    const std::function<bool(std::size_t index)> &take)
  {
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < system.size(); ++i)
      {
        const Eigen::Vector3d X(system.x[i], system.y[i], system.z[i]);
        if ((!take || take(i)) && zone.region(X) == ZoneRegion::continuum &&
            zone.distance(X) < zone.outer_radius() + width)
          ids.push_back(system.id[i]);
      }
    std::sort(ids.begin(), ids.end());
    return ids;
  }

  namespace
  {
    std::vector<continuum::Vec3>
    as_points(const Field3 &rows)
    {
      std::vector<continuum::Vec3> v(static_cast<std::size_t>(rows.rows()));
      for (std::size_t a = 0; a < v.size(); ++a)
        for (int c = 0; c < 3; ++c)
          v[a][c] = rows(static_cast<Eigen::Index>(a), c);
      return v;
    }
  } // namespace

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
    std::vector<double> stiffness;
    for (const double beta : tether.beta())
      stiffness.push_back(beta * tether.parameters().stiffness);
    solid.set_point_springs(tether.anchor_points(), stiffness);
  }

  double
  CoupledDriver::window_length() const
  {
    return substeps * engine.time_step();
  }

  void
  CoupledDriver::set_padding(const std::vector<std::uint32_t>   &ids,
                             const std::vector<continuum::Vec3> &points)
  {
    if (!points.empty() && points.size() != ids.size())
      throw std::invalid_argument("CoupledDriver::set_padding: one point per padding particle");
    const auto &s = engine.system();
    padding_ids   = ids;
    padding_reference.clear();
    for (const auto id : ids)
      {
        const std::size_t i = s.index(id);
        padding_reference.push_back({s.x[i], s.y[i], s.z[i]});
      }
    padding_points = points.empty() ? padding_reference : points;
  }

  void
  CoupledDriver::place_padding()
  {
    if (padding_ids.empty())
      return;
    const auto values = solid.evaluate(padding_points);
    auto      &s      = engine.system();
    for (std::size_t p = 0; p < padding_ids.size(); ++p)
      {
        const std::size_t i = s.index(padding_ids[p]);
        s.x[i]              = padding_reference[p][0] + values.displacement[p][0];
        s.y[i]              = padding_reference[p][1] + values.displacement[p][1];
        s.z[i]              = padding_reference[p][2] + values.displacement[p][2];
        s.vx[i]             = values.velocity[p][0];
        s.vy[i]             = values.velocity[p][1];
        s.vz[i]             = values.velocity[p][2];
      }
  }

  void
  CoupledDriver::refresh_targets()
  {
    dealii::TimerOutput::Scope scope(timings, "transfer");
    place_padding();
    const auto values = solid.evaluate(tether.anchor_points());
    tether.set_targets(values.displacement, values.velocity, solid.time(), extrapolate);
    if (volume)
      {
        const auto [part, rate] = solid.coupled_volume();
        volume->set_continuum_part(part, rate, solid.time(), extrapolate);
      }
    if (area)
      {
        const auto [part, rate] = solid.coupled_area();
        area->set_continuum_part(part, rate, solid.time(), extrapolate);
      }
  }

  void
  CoupledDriver::couple_volume(PatchVolume &term)
  {
    volume = &term;
    average.average_constraint(term);
    refresh_targets();
  }

  void
  CoupledDriver::couple_area(PatchArea &term)
  {
    area = &term;
    average.average_constraint(term);
    refresh_targets();
  }

  CoupledDriver::Advance
  CoupledDriver::advance(const std::uint64_t steps)
  {
    Advance done;
    while (done.steps < steps)
      {
        if (pending == 0)
          average.reset();
        const auto piece = std::min<std::uint64_t>(substeps - pending, steps - done.steps);
        particles::Engine::RunResult result;
        {
          dealii::TimerOutput::Scope scope(timings, "particles");
          result = engine.run(piece);
        }
        pending += static_cast<unsigned int>(result.steps);
        done.steps += result.steps;
        if (pending == substeps || result.stop_reason)
          finish_window();
        if (result.stop_reason)
          {
            done.stop_reason = result.stop_reason;
            break;
          }
      }
    return done;
  }

  std::optional<std::string>
  CoupledDriver::advance_window()
  {
    return advance(substeps - pending).stop_reason;
  }

  void
  CoupledDriver::finish_window()
  {
    if (pending == 0)
      return;
    // The window's length from its step count, not from the difference of the particle clock:
    // that difference varies in its last bits from window to window, and the continuum's
    // backward-Euler matrix (hence its factorisation) is kept only for the same length.
    const double elapsed = static_cast<double>(pending) * engine.time_step();
    {
      // The tether's spring acts on the continuum implicitly, as point springs to the mean
      // coarse displacement of the particles: the same force as an explicit point load makes
      // the staggered scheme unstable as soon as the tether is stiffer than the elements. Its
      // damping stays on the particle side (relative to the continuum's velocity): a dashpot
      // load on the quasi-static continuum, which has no inertia to take it, is unstable too.
      dealii::TimerOutput::Scope scope(timings, "transfer");
      solid.set_point_spring_anchors(as_points(average.mean_coarse_displacement()));
      if (volume)
        solid.set_volume_coupling_state(average.mean_patch_part(*volume), volume->target());
      if (area)
        solid.set_area_coupling_state(average.mean_patch_part(*area), area->target());
    }
    tether_energy = average.mean_energy();
    {
      dealii::TimerOutput::Scope scope(timings, "continuum");
      solid.advance_window(elapsed);
    }
    refresh_targets();
    pending = 0;
    ++n_windows;
  }
} // namespace cellmech::coupling
