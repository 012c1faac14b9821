#include "cases/common/coupled_cell.h"

#include "cases/common/continuum_setup.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/result_sink.h"
#include "continuum/mpi_environment.h"
#include "particles/forces/pair_dpd.h"
#include "particles/io/particle_output.h"
#include "particles/membrane/membrane_area.h"

#include <deal.II/base/parameter_handler.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>

namespace cellmech
{
  using namespace particles;

  void
  declare_cell_model(dealii::ParameterHandler &prm)
  {
    prm.declare_entry(
        "Model",
        "particles",
        dealii::Patterns::Selection("particles|coupled|continuum"),
        "[-] The cell as particles only; coupled: particles in the patch around the tool, a "
        "finite-element viscoelastic cell elsewhere (section Coupling, docs/coupling.md); "
        "continuum: finite elements only (cases/continuum_indentation, "
        "cases/continuum_aspiration).");
  }

  CellModel
  parse_cell_model(const dealii::ParameterHandler &prm)
  {
    const std::string m = prm.get("Model");
    return m == "coupled" ? CellModel::coupled
                          : (m == "continuum" ? CellModel::continuum : CellModel::particles);
  }

  void
  CoupledCellScene::declare_parameters(dealii::ParameterHandler &prm, const bool dish)
  {
    coupling::CouplingParameters::declare_parameters(prm);
    CellPatchParameters::declare_parameters(prm);
    if (dish)
      {
        prm.enter_subsection("Coupling");
        prm.declare_entry("Flattening fraction",
                          "0.3",
                          dealii::Patterns::Double(0, 0.95),
                          "[-] Radius of the finite-element cell's flat contact with the dish, "
                          "over the cell radius; the flat face is clamped (the substrate).");
        prm.leave_subsection();
      }
    continuum::Parameters::declare_parameters(prm);
    // The bulk defaults to the calibrated bulk of the coupled cases,
    // cases/common/calibrated_bulk_coupled.prm (docs/bulk.md): the Prony fit of the particle
    // cytoskeleton's G'(f), G''(f) with relaxation times >= 0.1, 20 windows of 10 steps, so that
    // the windows resolve the branch, and G_inf the G' of the lowest frequency, the equilibrium
    // plateau that a slow indentation sees (a free fit extrapolates it to 30, half the data's).
    // Copied, not included, so that every coupled scene has it;
    // CalibratedBulkDefault.CoupledCasesDefaultToTheCoupledFragment keeps the two equal. The mesh
    // defaults to one refinement around the patch.
    prm.enter_subsection("Continuum");
    prm.enter_subsection("Material");
    prm.set("Long-term shear modulus", "74.49999999999999");
    prm.set("Poisson ratio", "0.3");
    prm.set("Bulk modulus", "0");
    prm.set("Branch shear moduli", "47.92462949519123");
    prm.set("Branch relaxation times", "0.1");
    prm.leave_subsection();
    prm.enter_subsection("Geometry");
    prm.set("Global refinements", "1");
    prm.set("Local refinements", "2");
    prm.leave_subsection();
    // On a dish a window is one backward-Euler step with a direct solve: the small-strain ball
    // without contacts is linear, every window has the same length, so the factorisation of the
    // first window serves all (docs/coupling.md, Windows). A ball held by contacts (no dish:
    // the holding pipette) keeps IDA with CG + AMG: the penalty contact's Newton iteration did
    // not converge in backward-Euler windows (microinjection_coupled_small, t = 1.64, 50
    // iterations with halved steps), and each iteration would refactorise. With IDA each
    // window's new loads restart the integrator, and tighter tolerances only shorten its steps
    // below the window's own error.
    prm.enter_subsection("Linear solver");
    prm.set("Solver", dish ? "direct" : "cg-amg");
    prm.set("Direct solver", "cholmod");
    prm.set("Tolerance", "1e-8");
    prm.leave_subsection();
    prm.enter_subsection("Time integration");
    prm.set("Window scheme", dish ? "backward-euler" : "ida");
    prm.set("Initial step", "5e-3");
    prm.set("Relative tolerance", "1e-3");
    prm.set("Absolute tolerance", "1e-6");
    prm.leave_subsection();
    prm.leave_subsection();
  }

  void
  CoupledCellScene::parse_parameters(dealii::ParameterHandler &prm)
  {
    coupling.parse_parameters(prm);
    patch.parse_parameters(prm);
    if (dish)
      {
        prm.enter_subsection("Coupling");
        flattening = prm.get_double("Flattening fraction");
        prm.leave_subsection();
      }
    else
      flattening = 0;
    continuum_setup::parse_solid(prm, continuum);
  }

  namespace
  {
    continuum::Vec3
    zero_displacement(const continuum::Vec3 &, double)
    {
      return {0, 0, 0};
    }

    // Under mpirun the particles run replicated: they see the same finite-element values (each
    // point is evaluated by the one rank that owns it, the others add zeros) and the same
    // counter-based random numbers, so their states must agree bit for bit. A hash of the
    // positions and velocities, compared across the ranks, says that they do.
    /// The ball's share of the cell, 1 - alpha: the weight of its surface membrane and of its
    /// parts of the shared volume and area.
    std::function<double(const continuum::Vec3 &)>
    ball_weight(const coupling::HandshakeZone &zone)
    {
      return [zone](const continuum::Vec3 &x) {
        return 1 - zone.alpha(Eigen::Vector3d(x[0], x[1], x[2]));
      };
    }

    void
    require_replicated_particles(const ParticleSystem &system)
    {
      int n_ranks = 1;
      MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
      if (n_ranks == 1)
        return;
      std::uint64_t hash = 1469598103934665603ull;
      auto          mix  = [&hash](double v) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof bits);
        hash = (hash ^ bits) * 1099511628211ull;
      };
      for (std::uint32_t id = 0; id < system.size(); ++id)
        {
          const std::size_t i = system.index(id);
          for (const double v :
               {system.x[i], system.y[i], system.z[i], system.vx[i], system.vy[i], system.vz[i]})
            mix(v);
        }
      std::uint64_t low = 0, high = 0;
      MPI_Allreduce(&hash, &low, 1, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD);
      MPI_Allreduce(&hash, &high, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
      if (low != high)
        throw RunFailure("coupled run: the particles differ between the MPI ranks at step " +
                         std::to_string(system.step));
    }
  } // namespace

  continuum::Parameters
  continuum_cell_parameters(const CoupledCellScene                        &scene,
                            const WholeCellParameters                     &cell,
                            const Eigen::Vector3d                         &refinement_centre,
                            const double                                   refinement_radius,
                            const std::shared_ptr<const RelaxedCellShape> &rest_shape)
  {
    continuum::Parameters p        = scene.continuum;
    p.geometry.shape               = "ball";
    p.geometry.ball_center         = {cell.centre.x(), cell.centre.y(), cell.centre.z()};
    p.geometry.ball_radius         = cell.radius;
    p.geometry.flattening_fraction = scene.flattening;
    p.geometry.refinement_center   = {
          refinement_centre.x(), refinement_centre.y(), refinement_centre.z()};
    if (!(p.geometry.refinement_radius > 0))
      p.geometry.refinement_radius = refinement_radius;
    // Depth of the dish's plane below the centre (a ball without a dish has none).
    const double R    = cell.radius;
    const double a    = scene.flattening * R;
    const bool   flat = scene.dish && scene.flattening > 0;
    const double plane_depth =
        flat ? std::sqrt(R * R - a * a) : std::numeric_limits<double>::infinity();
    if (flat)
      {
        // The flat contact is refined as the patch is: on the coarse cells of a ball of two
        // refinements a contact of 0.3 R holds no whole face, and the ball would have no
        // clamped boundary (setup refuses that).
        p.geometry.extra_refinements.push_back(
            {{cell.centre.x(), cell.centre.y(), cell.centre.z() - plane_depth}, a});
      }
    if (rest_shape)
      {
        // Along each ray from the centre the ball's surface (sphere, or the dish's plane) goes
        // to the relaxed membrane and every point in between in proportion.
        const Eigen::Vector3d c = cell.centre;
        p.geometry.vertex_map   = [rest_shape, c, R, plane_depth](const continuum::Vec3 &x) {
          const Eigen::Vector3d r(x[0] - c.x(), x[1] - c.y(), x[2] - c.z());
          const double          s = r.norm();
          if (!(s > 1e-12 * R))
            return x;
          const Eigen::Vector3d u       = r / s;
          const double          surface = u.z() < 0 ? std::min(R, plane_depth / -u.z()) : R;
          const Eigen::Vector3d y       = c + (s / surface) * rest_shape->surface_radius(u) * u;
          return continuum::Vec3{y.x(), y.y(), y.z()};
        };
      }
    return p;
  }

  double
  surface_membrane_area_modulus(const WholeCellParameters &cell, const bool global_area)
  {
    return 2 * cell.wlc.mu0 + cell.area.kd + (global_area ? 0.0 : cell.area.ka);
  }

  void
  clamp_on_dish(continuum::ViscoelasticSolid &ball)
  {
    ball.add_dirichlet(1, {true, true, true}, zero_displacement, false);
  }

  void
  set_up_cell_ball(continuum::ViscoelasticSolid &ball)
  {
    try
      {
        ball.setup();
      }
    catch (const continuum::ContinuumInputError &e)
      {
        // The ball's geometry comes from the cell and the Coupling section (the flattening).
        throw InputError((e.parameter() == "Flattening fraction" ? "Coupling/" : "Continuum/") +
                         e.parameter() + ": " + e.reason());
      }
  }

  CoupledCell::CoupledCell(const CoupledCellScene                                         &scene,
                           const WholeCellParameters                                      &cell,
                           WholeCellRun                                                   &run,
                           const std::vector<std::shared_ptr<continuum::ContactBoundary>> &supports)
  {
    CellPatch *patch = run.cell_patch();
    if (!patch)
      throw std::logic_error("CoupledCell: the run was not built as a patch");
    Engine         &engine = run.engine();
    ParticleSystem &system = run.system();
    handshake              = scene.coupling.zone;
    handshake.centre       = patch->centre;
    const Box &box         = engine.box();
    // The cap's triangles keep their own areas with k_d (their areas as built, as the other
    // terms' rest values are); its total area is the whole membrane's business (couple_area
    // below), not the cap's alone.
    std::unique_ptr<MembraneArea> cap_area;
    if (scene.coupling.area_constraint)
      {
        MembraneArea::Parameters local = cell.area;
        local.ka                       = 0;
        cap_area = std::make_unique<MembraneArea>(patch->cell.mesh, system, box, local);
      }
    // In the particle cell's relaxed shape from here on (Coupling/Rest shape), where the
    // weights are measured.
    move_to_rest_shape(*patch, system);
    rest_shape = patch->rest_shape;

    // Every piece of the cell once: the patch's terms scaled by alpha (bonded ones at their
    // centres as built, pairs by the mean of their particles' weights)...
    // Under force blending the bonded terms weigh each member instead (docs/coupling.md, Energy
    // and force blending); the viscous bonds and the pairs stay pairwise.
    const auto        zone  = handshake;
    const WeightField alpha = [zone](const Eigen::Vector3d &X) { return zone.alpha(X); };
    const auto       &terms = run.cell_terms();
    blend                   = scene.coupling.blending;
    if (terms.wlc)
      terms.wlc->set_weight_field(alpha, system, box, blend);
    if (terms.bending)
      terms.bending->set_weight_field(alpha, system, box, blend);
    if (terms.viscous)
      terms.viscous->set_weight_field(alpha, system, box);
    for (auto *bonds : {terms.filament_bonds, terms.acp_bonds, terms.link_bonds})
      if (bonds)
        bonds->set_weight_field(alpha, system, box, blend);
    for (auto *angles : {terms.filament_angles, terms.acp_angles})
      if (angles)
        angles->set_weight_field(alpha, system, box, blend);
    if (cap_area)
      {
        cap_area->set_weight_field(alpha, system, box, blend);
        engine.add_force_term(std::move(cap_area));
      }
    const auto          cell_species = whole_cell_mask(system.species_table());
    std::vector<double> pair_weight(system.size(), 1.0);
    for (std::size_t i = 0; i < system.size(); ++i)
      if (cell_species[system.species[i]])
        pair_weight[system.id[i]] =
            handshake.alpha(Eigen::Vector3d(system.x[i], system.y[i], system.z[i]));
    run.pair_term()->set_particle_weights(pair_weight, blend);

    // ... the ball's material by 1 - alpha, its surface membrane (the particle membrane's
    // continuum moduli) by 1 - alpha as well.
    const continuum::Parameters p = continuum_cell_parameters(
        scene, cell, patch->centre, patch->particle_radius() + 1.0, patch->rest_shape);
    continuum::ensure_mpi_initialized();
    // The particles are replicated on every rank and fail together: rank 0 writes their last
    // good state (MPI is up only now, so the run set the path on every rank).
    if (!writes_output())
      engine.set_failure_state_path({});
    ball = std::make_unique<continuum::ViscoelasticSolid>(p, MPI_COMM_WORLD);
    // A failed window saves the ball as it was before it (the particles' last good state is
    // the engine's file).
    ball->set_failure_state_path(
        (run.context().results.directory() / "last_good_continuum.h5").string());
    if (scene.dish)
      clamp_on_dish(*ball);
    else if (supports.empty())
      throw std::logic_error("CoupledCell: a ball without a dish needs contacts to hold it");
    for (const auto &contact : supports)
      ball->add_contact(contact);
    ball->set_material_weight(coupling::material_weight(handshake, scene.coupling.material_floor),
                              blend == Blending::force ? continuum::MaterialWeighting::nodal_force
                                                       : continuum::MaterialWeighting::stiffness);
    const double far = scene.coupling.far_membrane;
    const double mu0 = far * cell.wlc.mu0;
    const double area_modulus =
        far * surface_membrane_area_modulus(cell, scene.coupling.area_constraint);
    ball->set_surface_membrane(0, mu0, area_modulus, ball_weight(handshake));
    set_up_cell_ball(*ball);

    // The handshake particles, tied to the ball where they meet it: membrane vertices lie on
    // the sphere (or the rest shape's surface), outside the mesh's faces (bilinear patches
    // between vertices on it) by up to about h^2 / (8 R); their anchors are pulled in by that,
    // doubled until every one lies in the mesh.
    const auto ids = coupling::handshake_particles(
        system, handshake, [&](std::size_t i) { return cell_species[system.species[i]]; });
    if (ids.empty())
      throw InputError("Coupling/Handshake width: no particle of the cell lies in the handshake "
                       "shell");
    const double h             = p.geometry.finest_cell_size();
    const auto   points_inside = [&](const std::vector<std::uint32_t> &of) {
      double                                   inset = h * h / (8 * cell.radius) + 1e-6;
      std::vector<continuum::Vec3>             points;
      std::vector<continuum::InterpolationRow> found;
      for (int attempt = 0;; ++attempt, inset *= 2)
        {
          points.clear();
          for (const auto id : of)
            {
              const std::size_t     i = system.index(id);
              Eigen::Vector3d       X(system.x[i], system.y[i], system.z[i]);
              const Eigen::Vector3d r = X - cell.centre;
              const double surface    = rest_shape ? rest_shape->surface_radius(r) : cell.radius;
              if (r.norm() > surface - inset)
                X = cell.centre + (surface - inset) * r.normalized();
              points.push_back({X.x(), X.y(), X.z()});
            }
          try
            {
              found = ball->interpolation_rows(points);
              return std::pair{points, found};
            }
          catch (const std::invalid_argument &)
            {
              if (attempt == 8)
                throw;
            }
        }
    };
    auto [anchors, rows] = points_inside(ids);
    {
      std::set<std::vector<std::uint64_t>> cells;
      for (const auto &row : rows)
        {
          auto nodes = row.nodes;
          std::sort(nodes.begin(), nodes.end());
          cells.insert(nodes);
        }
      particles_per_cell = static_cast<double>(ids.size()) / static_cast<double>(cells.size());
    }
    coupling::TetherParameters tp = scene.coupling.tether;
    tp.kBT                        = cell.noise_kBT;
    auto tether                   = std::make_unique<coupling::HandshakeTether>(
        system, box, handshake, ids, std::move(anchors), rows, tp);
    tether_term = tether.get();
    engine.add_force_term(std::move(tether));
    average       = engine.attach(std::make_unique<coupling::WindowLoadAverage>(*tether_term));
    window_driver = std::make_unique<coupling::CoupledDriver>(
        engine, *ball, *tether_term, *average, scene.coupling.substeps, scene.coupling.extrapolate);
    if (blend == Blending::force)
      {
        const auto padding =
            coupling::padding_particles(system, handshake, patch->padding, [&](std::size_t i) {
              return cell_species[system.species[i]];
            });
        window_driver->set_padding(padding, points_inside(padding).first);
        padding_count = padding.size();
      }
    window_driver->refresh_targets();
    if (scene.coupling.volume_constraint && cell.volume.kv > 0)
      couple_volume(cell, *patch, engine);
    if (scene.coupling.area_constraint && cell.area.ka > 0)
      couple_area(cell, *patch, engine);

    run.set_window_runner([this, &engine](unsigned long long                             steps,
                                          const std::function<void(unsigned long long)> &tick) {
      // In pieces of at most a window, so that the case's progress ticks as before.
      Engine::RunResult  result;
      unsigned long long done = 0;
      while (done < steps)
        {
          const auto piece = std::min<unsigned long long>(
              window_driver->substeps_per_window() - window_driver->pending_steps(), steps - done);
          const auto advanced = window_driver->advance(piece);
          done += advanced.steps;
          tick(done);
          if (advanced.stop_reason)
            {
              result.stop_reason = advanced.stop_reason;
              break;
            }
        }
      result.steps = done;
      require_replicated_particles(engine.system());
      return result;
    });
    // The run's checkpoints now hold the whole coupled state: particles, ball and windows.
    if (RunCheckpoint *checkpoint = run.context().checkpoint)
      checkpoint->set_state(
          [this](const std::filesystem::path &prefix) { window_driver->write_checkpoint(prefix); },
          [this](const std::filesystem::path &prefix) { window_driver->read_checkpoint(prefix); });
  }

  void
  CoupledCell::couple_volume(const WholeCellParameters &cell,
                             const CellPatch           &patch,
                             Engine                    &engine)
  {
    // One origin for both parts, the cell centre: the weights add up to one across the
    // handshake shell, so the two parts together are the volume of one closed surface.
    auto term = std::make_unique<coupling::PatchVolume>(patch.cell.mesh.triangle_ids(),
                                                        engine.system(),
                                                        engine.box(),
                                                        handshake,
                                                        cell.centre,
                                                        cell.volume.kv,
                                                        blend);
    ball->set_volume_coupling(ball_weight(handshake),
                              {cell.centre.x(), cell.centre.y(), cell.centre.z()},
                              cell.volume.kv);
    const double cap_part  = term->patch_part(engine.system(), engine.box());
    const double ball_part = ball->coupled_volume().first;
    // With a rest shape too the target is the volume the cell starts with, not the relaxed
    // particle cell's distance from its own: that cell's pressure and tension are balanced by
    // its network pushing outwards, which the ball, stress-free in that shape, does not do
    // (docs/coupling.md, Rest shape).
    const double V0 = cap_part + ball_part;
    if (!(cap_part > 0 && V0 > 0))
      throw std::logic_error("CoupledCell: the cap's triangles are not oriented outwards (cap "
                             "volume " +
                             std::to_string(cap_part) + ")");
    term->set_target(V0);
    ball->set_volume_coupling_state(cap_part, V0);
    volume_term = term.get();
    engine.add_force_term(std::move(term));
    window_driver->couple_volume(*volume_term);
  }

  void
  CoupledCell::couple_area(const WholeCellParameters &cell, const CellPatch &patch, Engine &engine)
  {
    // The target is the two parts' sum as built: the membrane starts stress-free in area, as
    // the particles-only cell's does (its A0 is its initial area).
    auto term = std::make_unique<coupling::PatchArea>(patch.cell.mesh.triangle_ids(),
                                                      engine.system(),
                                                      engine.box(),
                                                      handshake,
                                                      cell.centre,
                                                      cell.area.ka,
                                                      blend);
    ball->set_area_coupling(ball_weight(handshake), cell.area.ka);
    const double cap_part = term->patch_part(engine.system(), engine.box());
    const double A0       = cap_part + ball->coupled_area().first;
    term->set_target(A0);
    ball->set_area_coupling_state(cap_part, A0);
    area_term = term.get();
    engine.add_force_term(std::move(term));
    window_driver->couple_area(*area_term);
  }

  void
  CoupledCell::report(ResultSink &results, double particle_potential_energy)
  {
    if (volume_term)
      {
        // The ball's part at the last window's end, the cap's of the last particle step.
        const double V = ball->coupled_volume().first + volume_term->last_patch_part();
        results.set_result("coupled_volume_target", volume_term->target());
        results.set_result("coupled_volume_change",
                           (V - volume_term->target()) / volume_term->target());
      }
    if (area_term)
      {
        const double A = ball->coupled_area().first + area_term->last_patch_part();
        results.set_result("coupled_area_target", area_term->target());
        results.set_result("coupled_area_change", (A - area_term->target()) / area_term->target());
      }
    if (rest_shape)
      {
        // What the rest shape's particle cell carries and the coupled cell starts without.
        results.set_result("rest_shape_area_strain", rest_shape->area_strain());
        results.set_result("rest_shape_volume_strain", rest_shape->volume_strain());
      }
    results.set_result("coupling_particles", static_cast<double>(tether_term->ids().size()));
    results.set_result("coupling_fe_dofs", static_cast<double>(ball->n_dofs()));
    results.set_result("handshake_particles_per_cell", particles_per_cell);
    if (padding_count > 0)
      results.set_result("coupling_padding_particles", static_cast<double>(padding_count));
    results.set_result("tether_energy_fraction",
                       window_driver->last_tether_energy() /
                           std::max(std::abs(particle_potential_energy), 1e-300));
    const auto wall = window_driver->timer().get_summary_data(dealii::TimerOutput::total_wall_time);
    for (const char *section : {"particles", "continuum", "transfer"})
      {
        const auto it = wall.find(section);
        results.set_result(std::string("coupling_wall_time_") + section + "_s",
                           it == wall.end() ? 0.0 : it->second);
      }
    results.set_result("coupling_windows", static_cast<double>(window_driver->windows()));
    // How often the continuum built its matrix's factorisation or preconditioner: once per
    // distinct window length with the backward-Euler windows.
    results.set_result("coupling_fe_matrix_setups",
                       static_cast<double>(ball->statistics().preconditioner_setups));
  }

  void
  CoupledCell::output(const std::string &directory,
                      const std::string &instant,
                      const std::string &particle_state,
                      const std::size_t  n_particles)
  {
    window_driver->finish_window();
    ball->output_results(directory, instant + "_continuum");
    if (!writes_output())
      return;
    // One instant, two grids in one spatial collection: the mesh in its reference positions with
    // its displacement (ParaView: Warp By Vector), the particles where they are.
    write_file_atomically(
        std::filesystem::path(directory) / (instant + "_coupled.xdmf"),
        "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
        "<Xdmf Version=\"2.0\">\n  <Domain>\n    <Grid Name=\"" +
            instant + "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n" +
            ball->last_output_xdmf_grid(3) +
            particles::io::checkpoint_xdmf_grid(particle_state, n_particles, "      ") +
            "    </Grid>\n  </Domain>\n</Xdmf>\n");
  }
} // namespace cellmech
