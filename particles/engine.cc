#include "particles/engine.h"

#include "particles/forces/external_field.h"
#include "particles/forces/pair_dpd.h"
#include "particles/io/hdf5_file.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <string_view>

namespace cellmech::particles
{
  namespace
  {
    /// Scoped timer section that costs nothing when no TimerOutput is attached.
    class MaybeScope
    {
    public:
      MaybeScope(dealii::TimerOutput *timer, const char *section)
      {
        if (timer)
          scope.emplace(*timer, section);
      }

    private:
      std::optional<dealii::TimerOutput::Scope> scope;
    };
  } // namespace

  struct Engine::Snapshot
  {
    std::vector<double>        x, y, z, vx, vy, vz;
    std::vector<std::int64_t>  fx, fy, fz;
    std::vector<int>           ix, iy, iz;
    std::vector<std::uint32_t> id;
    double                     time  = 0;
    std::uint64_t              step  = 0;
    bool                       valid = false;
  };

  void
  Engine::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Integrator");
    prm.declare_entry(
        "Time step", "0.01", dealii::Patterns::Double(0.0), "[time] DPD time step dt.");
    prm.declare_entry("Lambda",
                      "0.5",
                      dealii::Patterns::Double(0.0, 1.0),
                      "[-] Groot-Warren velocity-prediction factor; 0.5 is plain velocity-Verlet.");
    prm.declare_entry("Seed",
                      "1",
                      dealii::Patterns::Integer(0, 2147483647),
                      "[-] Seed of the counter-based random numbers of all stochastic forces.");
    prm.declare_entry(
        "Max displacement per step",
        "0.25",
        dealii::Patterns::Double(0.0, 1.0),
        "[cutoff] A particle moving farther than this fraction of the smallest cutoff in "
        "one step stops the run as unstable (time step too large).");
    prm.declare_entry(
        "Snapshot interval",
        "1000",
        dealii::Patterns::Integer(0),
        "[steps] Steps between in-memory copies of the last good state, written out if "
        "the run becomes unstable (0: none).");
    prm.leave_subsection();
    prm.enter_subsection("Neighbour list");
    prm.declare_entry(
        "Skin",
        "0.3",
        dealii::Patterns::Double(0.0),
        "[length] Verlet skin: lists hold pairs within rc + skin and are rebuilt when a "
        "particle could have moved half the skin.");
    prm.leave_subsection();
  }

  void
  Engine::Parameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Integrator");
    time_step         = prm.get_double("Time step");
    lambda            = prm.get_double("Lambda");
    seed              = static_cast<std::uint32_t>(prm.get_integer("Seed"));
    max_step_fraction = prm.get_double("Max displacement per step");
    snapshot_interval = static_cast<unsigned int>(prm.get_integer("Snapshot interval"));
    prm.leave_subsection();
    prm.enter_subsection("Neighbour list");
    skin = prm.get_double("Skin");
    prm.leave_subsection();
  }

  Engine::Engine(ParticleSystem &system, Box box, const Parameters &parameters)
      : particles(system)
      , simulation_box(std::move(box))
      , params(parameters)
      , integrator(parameters.time_step, parameters.lambda)
      , snapshot(std::make_unique<Snapshot>())
  {
  }

  Engine::~Engine() = default;

  void
  Engine::add_force_term(std::unique_ptr<ForceTerm> term)
  {
    terms.push_back(std::move(term));
    if (prepared)
      prepare();
  }

  RigidBody &
  Engine::add_rigid_body(RigidBody body)
  {
    bodies.push_back(std::move(body));
    return bodies.back();
  }

  const RigidBody &
  Engine::rigid_body(const std::string &name) const
  {
    for (const auto &b : bodies)
      if (b.name() == name)
        return b;
    throw std::invalid_argument("no rigid body named '" + name + "'");
  }

  void
  Engine::set_body_motion(const std::string     &name,
                          PrescribedMotion       motion,
                          const Eigen::Vector3d &pivot,
                          std::optional<double>  start_time)
  {
    const RigidBody &old = rigid_body(name);
    auto             it  = bodies.begin() + (&old - bodies.data());
    *it                  = RigidBody(old.name(),
                    old.members(),
                    particles,
                    std::move(motion),
                    pivot,
                    start_time.value_or(particles.time));
  }

  void
  Engine::add_plugin(std::unique_ptr<EnginePlugin> plugin)
  {
    attached_plugins.push_back(std::move(plugin));
  }

  void
  Engine::remove_plugin(const EnginePlugin *plugin)
  {
    const auto it = std::find_if(attached_plugins.begin(),
                                 attached_plugins.end(),
                                 [plugin](const auto &p) { return p.get() == plugin; });
    if (it == attached_plugins.end())
      throw std::invalid_argument("remove_plugin: the plugin is not attached to this engine");
    attached_plugins.erase(it);
  }

  bool
  Engine::momentum_conserved() const
  {
    const auto &p = simulation_box.periodic();
    return p[0] && p[1] && p[2] && particles.count_dynamic() == particles.size() &&
           std::all_of(
               terms.begin(), terms.end(), [](const auto &t) { return t->conserves_momentum(); });
  }

  bool
  Engine::plugins_want_observables(const std::uint64_t step) const
  {
    return std::any_of(attached_plugins.begin(),
                       attached_plugins.end(),
                       [step](const auto &plugin) { return plugin->wants_observables(step); });
  }

  void
  Engine::setup()
  {
    const bool for_plugins = plugins_want_observables(particles.step);
    prepare(for_plugins ? &plugin_observables : nullptr);
    PluginContext context = plugin_context();
    context.observables   = for_plugins ? &plugin_observables : nullptr;
    for (const auto &plugin : attached_plugins)
      plugin->setup(context);
    poll_stop_requests();
  }

  void
  Engine::prepare(Observables *observables, const ListBuild *list_from)
  {
    const std::size_t n = particles.size();
    particles.shrink_to_fit();
    kernel_state.resize(n);
    particles.force.resize(n);

    PairCutoffTable cutoffs(particles.species_table().size());
    for (const auto &t : terms)
      t->request_cutoffs(cutoffs);
    if (cutoffs.max_cutoff() > 0)
      {
        list            = std::make_unique<NeighbourList>(cutoffs, params.skin);
        max_step_length = params.max_step_fraction * cutoffs.min_active_cutoff();
      }
    else
      {
        list.reset();
        const auto &L   = simulation_box.lengths();
        max_step_length = params.max_step_fraction * std::min({L[0], L[1], L[2]});
      }

    // Velocities of the first step's dissipative forces are the current ones.
    for (std::size_t i = 0; i < n; ++i)
      kernel_state.set_velocity(
          i, particles.vx[i], particles.vy[i], particles.vz[i], particles.id[i]);
    for (const auto &b : bodies)
      b.place(particles, simulation_box, kernel_state, particles.time);
    refresh_kernel_positions();
    if (list)
      rebuild_neighbour_list(list_from);
    else
      {
        for (const auto &term : terms)
          term->on_reorder(particles);
        for (const auto &plugin : attached_plugins)
          plugin->on_reorder(particles);
      }
    stop_reason.reset();
    try
      {
        if (observables)
          observables->term_energy.clear();
        evaluate_forces(observables, nullptr);
        if (observables)
          finish_observation(*observables, nullptr);
      }
    catch (const InstabilityError &e)
      {
        throw InstabilityError("instability: " + std::string(e.what()) +
                               " in the initial state (step " + std::to_string(particles.step) +
                               ")");
      }
    take_snapshot();
    prepared = true;
  }

  PluginContext
  Engine::plugin_context()
  {
    return {particles,
            simulation_box,
            list.get(),
            particles.time,
            integrator.time_step(),
            particles.step,
            params.seed,
            this};
  }

  void
  Engine::evaluate_forces(Observables *observables, const ObservationBins *bins)
  {
    if (attached_plugins.empty())
      {
        compute_forces(observables, bins);
        return;
      }
    // No timer sections here: most plugins leave these points empty, and a section costs more
    // than an empty call. A plugin that does work here books it under the force terms' sections.
    PluginContext context = plugin_context();
    for (const auto &plugin : attached_plugins)
      plugin->before_forces(context);
    compute_forces(observables, bins);
    for (const auto &plugin : attached_plugins)
      plugin->after_forces(context, particles.force);
  }

  void
  Engine::run_end_of_step(const Observables *observables)
  {
    if (attached_plugins.empty())
      return;
    PluginContext context = plugin_context();
    context.observables   = observables;
    for (const auto &plugin : attached_plugins)
      {
        {
          MaybeScope scope(timer, plugin->timer_section());
          plugin->end_of_step(context);
        }
        if (!stop_reason)
          if (auto reason = plugin->stop_request())
            stop_reason = plugin->name() + ": " + *reason;
        context.stopping = stop_reason.has_value();
      }
  }

  void
  Engine::poll_stop_requests()
  {
    for (const auto &plugin : attached_plugins)
      if (auto reason = plugin->stop_request())
        {
          stop_reason = plugin->name() + ": " + *reason;
          return;
        }
  }

  void
  Engine::refresh_kernel_positions()
  {
    const std::size_t n = particles.size();
    const double      t = particles.time;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      {
        if (particles.mobility[i] == Mobility::dynamic)
          {
            const double vx_before = particles.vx[i];
            simulation_box.wrap(particles.x[i],
                                particles.y[i],
                                particles.z[i],
                                particles.vx[i],
                                particles.image_x[i],
                                particles.image_y[i],
                                particles.image_z[i],
                                t);
            // Crossing a Lees-Edwards boundary changes v_x; the predicted velocity the dissipative
            // forces use changes with it.
            kernel_state.add_to_u(i, particles.vx[i] - vx_before);
          }
        kernel_state.set_position(
            i, particles.x[i], particles.y[i], particles.z[i], particles.species[i]);
      }
  }

  void
  Engine::rebuild_neighbour_list(const ListBuild *earlier)
  {
    if (earlier)
      {
        // Build from the earlier positions and time, then put the current ones back.
        const std::size_t n = particles.size();
        const auto        x = particles.x, y = particles.y, z = particles.z;
        const double      t = particles.time;
        for (std::size_t i = 0; i < n; ++i)
          {
            const auto id  = particles.id[i];
            particles.x[i] = earlier->x.at(id);
            particles.y[i] = earlier->y.at(id);
            particles.z[i] = earlier->z.at(id);
          }
        list->build(particles, simulation_box, earlier->time);
        particles.x    = x;
        particles.y    = y;
        particles.z    = z;
        particles.time = t;
        last_build     = *earlier;
      }
    else
      {
        list->build(particles, simulation_box, particles.time);
        const std::size_t n = particles.size();
        last_build.x.resize(n), last_build.y.resize(n), last_build.z.resize(n);
        for (std::size_t i = 0; i < n; ++i)
          {
            const auto id    = particles.id[i];
            last_build.x[id] = particles.x[i];
            last_build.y[id] = particles.y[i];
            last_build.z[id] = particles.z[i];
          }
        last_build.time = particles.time;
      }
    // The list refers to the cell order: bring every per-particle array into it.
    const auto &order = list->order();
    // Forces are not carried along: compute_forces() follows every rebuild and overwrites them.
    particles.permute(order, /*with_forces=*/false);
    // The predicted velocities (with their ids) were computed in the old order; the position
    // records are refreshed below. Those serve as the scratch of the permutation.
    const std::size_t   n      = order.size();
    constexpr auto      record = KernelState::record;
    std::vector<float> &from = kernel_state.velocities, &to = kernel_state.positions;
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < n; ++k)
      std::memcpy(to.data() + record * k, from.data() + record * order[k], record * sizeof(float));
    from.swap(to);
    for (const auto &term : terms)
      term->on_reorder(particles);
    for (const auto &plugin : attached_plugins)
      plugin->on_reorder(particles);
    refresh_kernel_positions();
  }

  void
  Engine::compute_forces(Observables *observables, const ObservationBins *bins)
  {
    particles.force.clear();
    std::vector<VirialTally> total;
    std::vector<VirialTally> per_term;
    const std::size_t        n_bins = (observables && bins) ? bins->size() : 1;
    if (observables)
      {
        total.assign(n_bins, VirialTally{});
        if (bins)
          bins->assign(particles, bin_of);
        else
          bin_of.clear();
      }
    // One timer section for a run of consecutive terms of the same section (the membrane's,
    // the network's): a section costs two clock reads of the CPU time (getrusage, a system
    // call), about 5 % of a coupled cell's step when every term took its own.
    std::optional<dealii::TimerOutput::Scope> scope;
    std::string_view                          section;
    for (const auto &term : terms)
      {
        if (timer && (!scope || term->timer_section() != section))
          {
            scope.reset();
            section = term->timer_section();
            scope.emplace(*timer, term->timer_section());
          }
        if (observables)
          per_term.assign(n_bins, VirialTally{});
        const ForceContext context{particles,
                                   simulation_box,
                                   list.get(),
                                   kernel_state,
                                   particles.time,
                                   integrator.time_step(),
                                   particles.step,
                                   params.seed,
                                   observables ? &per_term : nullptr,
                                   (observables && !bin_of.empty()) ? &bin_of : nullptr};
        term->compute(context, particles.force);
        if (const auto i = particles.force.first_non_finite())
          {
            // Caught in step() (or setup()), which adds the step and saves the last good state.
            std::ostringstream what;
            what << "force term '" << term->name()
                 << "' gave a non-finite force (NaN or inf) on particle " << particles.id[*i]
                 << " (" << particles.species_table().name(particles.species[*i]) << ") at ("
                 << particles.x[*i] << ", " << particles.y[*i] << ", " << particles.z[*i] << ")";
            throw InstabilityError(what.str());
          }
        if (observables)
          {
            double energy = 0;
            for (std::size_t b = 0; b < n_bins; ++b)
              {
                total[b] += per_term[b];
                energy += per_term[b].energy;
              }
            observables->term_energy[term->name()] += energy;
          }
      }
    for (auto &b : bodies)
      b.record_load(particles, particles.time);
    if (observables)
      {
        observables->bins.resize(n_bins);
        for (std::size_t b = 0; b < n_bins; ++b)
          observables->bins[b].potential = total[b];
      }
  }

  void
  Engine::step(Observables *observables, const ObservationBins *bins)
  {
    // A plugin that asks for this step's observables gets the caller's, or the engine's own.
    const bool for_plugins = plugins_want_observables(particles.step + 1);
    if (for_plugins && !observables)
      {
        observables = &plugin_observables;
        bins        = nullptr;
      }
    double max_move2 = 0;
    {
      MaybeScope scope(timer, "integration");
      max_move2 = integrator.drift_predict_and_wrap(
          particles, kernel_state, simulation_box, particles.time + integrator.time_step());
    }
    ++particles.step;
    particles.time += integrator.time_step();
    if (!(std::sqrt(max_move2) <= max_step_length))
      {
        // Which particle: the drift moved each dynamic particle by dt times its half-kicked
        // velocity.
        std::size_t worst        = 0;
        double      worst_speed2 = -1;
        for (std::size_t i = 0; i < particles.size(); ++i)
          {
            const double v2 = particles.vx[i] * particles.vx[i] +
                              particles.vy[i] * particles.vy[i] + particles.vz[i] * particles.vz[i];
            if (particles.mobility[i] == Mobility::dynamic && !(v2 <= worst_speed2))
              worst = i, worst_speed2 = v2;
          }
        std::ostringstream what;
        what << "unstable time step: particle " << particles.id[worst] << " ("
             << particles.species_table().name(particles.species[worst]) << ") moved "
             << (std::isfinite(max_move2) ? std::to_string(std::sqrt(max_move2))
                                          : std::string("NaN/inf"))
             << " in one step (limit " << max_step_length << ") to (" << particles.x[worst] << ", "
             << particles.y[worst] << ", " << particles.z[worst] << ") at step " << particles.step
             << ", t = " << particles.time << "; reduce Integrator/Time step (now "
             << integrator.time_step() << ")" << forces_before_the_jump(worst);
        fail(what.str());
      }
    if (!bodies.empty())
      {
        // Dynamic particles were wrapped and copied by the drift; frozen walls never move.
        MaybeScope scope(timer, "integration");
        for (const auto &b : bodies)
          b.place(particles, simulation_box, kernel_state, particles.time);
      }
    if (list)
      {
        MaybeScope scope(timer, "neighbour list");
        if (list->needs_rebuild(particles, simulation_box, particles.time))
          rebuild_neighbour_list();
      }
    if (observables)
      observables->term_energy.clear();
    try
      {
        evaluate_forces(observables, bins);
        {
          MaybeScope scope(timer, "integration");
          integrator.final_kick(particles);
        }
        if (observables)
          finish_observation(*observables, bins);
        run_end_of_step(for_plugins ? observables : nullptr);
      }
    catch (const InstabilityError &e)
      {
        fail(std::string(e.what()) + " at step " + std::to_string(particles.step) +
             ", t = " + std::to_string(particles.time));
      }
    if (params.snapshot_interval > 0 && particles.step % params.snapshot_interval == 0)
      take_snapshot();
  }

  Engine::RunResult
  Engine::run(std::uint64_t steps, const std::function<void(Engine &)> &after_each_step)
  {
    RunResult result;
    stop_reason.reset();
    poll_stop_requests();
    while (result.steps < steps && !stop_reason)
      {
        step();
        ++result.steps;
        if (after_each_step)
          after_each_step(*this);
      }
    result.stop_reason = stop_reason;
    if (stop_reason && !stop_state_path.empty())
      write_checkpoint(stop_state_path);
    return result;
  }

  void
  Engine::observe_now(Observables &observables, const ObservationBins *bins)
  {
    observables.term_energy.clear();
    evaluate_forces(&observables, bins);
    finish_observation(observables, bins);
  }

  void
  Engine::finish_observation(Observables &observables, const ObservationBins *bins) const
  {
    observables.time            = particles.time;
    observables.step            = particles.step;
    const ObservationBins whole = ObservationBins::whole_system();
    compute_kinetic_observables(
        particles, simulation_box, bins ? *bins : whole, bin_of, momentum_conserved(), observables);
    for (const auto &bin : observables.bins)
      observables.total.potential += bin.potential;
  }

  void
  Engine::set_failure_state_path(std::filesystem::path path)
  {
    failure_path = std::move(path);
    if (!snapshot->valid)
      take_snapshot();
  }

  void
  Engine::take_snapshot()
  {
    if (params.snapshot_interval == 0 || failure_path.empty())
      return;
    Snapshot &s = *snapshot;
    s.x = particles.x, s.y = particles.y, s.z = particles.z;
    s.vx = particles.vx, s.vy = particles.vy, s.vz = particles.vz;
    s.fx = particles.force.fx, s.fy = particles.force.fy, s.fz = particles.force.fz;
    s.ix = particles.image_x, s.iy = particles.image_y, s.iz = particles.image_z;
    s.id    = particles.id; // the particles are reordered between snapshots
    s.time  = particles.time;
    s.step  = particles.step;
    s.valid = true;
  }

  std::string
  Engine::forces_before_the_jump(const std::size_t worst)
  {
    // The drift moved each dynamic particle by dt times its velocity: step back to the positions
    // whose forces gave the jump and evaluate each term there on its own (the neighbour list was
    // valid for them). The run ends after this, so the state may be changed freely.
    const double dt = integrator.time_step();
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (particles.mobility[i] == Mobility::dynamic)
        {
          particles.x[i] -= dt * particles.vx[i];
          particles.y[i] -= dt * particles.vy[i];
          particles.z[i] -= dt * particles.vz[i];
        }
    const double before = particles.time - dt;
    for (const auto &b : bodies)
      b.place(particles, simulation_box, kernel_state, before);
    refresh_kernel_positions();
    struct Share
    {
      std::string name;
      double      magnitude;
    };
    std::vector<Share> shares;
    ForceBuffer        scratch;
    scratch.resize(particles.size());
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    for (const auto &term : terms)
      {
        scratch.clear();
        const ForceContext context{particles,
                                   simulation_box,
                                   list.get(),
                                   kernel_state,
                                   before,
                                   dt,
                                   particles.step - 1,
                                   params.seed,
                                   nullptr,
                                   nullptr};
        try
          {
            term->compute(context, scratch);
          }
        catch (const std::exception &e)
          {
            return "; at step " + std::to_string(particles.step - 1) + " " + term->name() +
                   " already failed: " + e.what();
          }
        const Eigen::Vector3d f(scratch.x(worst), scratch.y(worst), scratch.z(worst));
        total += f;
        shares.push_back({term->name(), f.norm()});
      }
    if (shares.empty())
      return "";
    std::stable_sort(shares.begin(), shares.end(), [](const Share &a, const Share &b) {
      return a.magnitude > b.magnitude;
    });
    std::ostringstream out;
    out.precision(3);
    out << "; largest force on it at step " << particles.step - 1 << ": " << shares[0].name
        << " |F| = " << shares[0].magnitude;
    for (std::size_t k = 1; k < std::min<std::size_t>(shares.size(), 3); ++k)
      out << ", then " << shares[k].name << " " << shares[k].magnitude;
    out << " (all terms " << total.norm() << ")";
    return out.str();
  }

  void
  Engine::fail(const std::string &what)
  {
    // Every report of an unstable run starts alike, whatever found it (the step monitor, a term,
    // a plugin), so that a user or a script can tell it from other failures.
    const std::string prefix  = "instability: ";
    std::string       message = what.rfind(prefix, 0) == 0 ? what : prefix + what;
    if (!failure_path.empty() && snapshot->valid)
      {
        // The snapshot was taken in an earlier memory order: put a copy of the system in id order
        // and place the snapshot's values by id.
        const Snapshot &s    = *snapshot;
        ParticleSystem  copy = particles;
        copy.permute(std::vector<std::uint32_t>(copy.index_of_id));
        for (std::size_t k = 0; k < s.id.size(); ++k)
          {
            const std::uint32_t i = s.id[k];
            copy.x[i] = s.x[k], copy.y[i] = s.y[k], copy.z[i] = s.z[k];
            copy.vx[i] = s.vx[k], copy.vy[i] = s.vy[k], copy.vz[i] = s.vz[k];
            copy.force.fx[i] = s.fx[k], copy.force.fy[i] = s.fy[k], copy.force.fz[i] = s.fz[k];
            copy.image_x[i] = s.ix[k], copy.image_y[i] = s.iy[k], copy.image_z[i] = s.iz[k];
          }
        copy.time = s.time, copy.step = s.step;
        try
          {
            write_checkpoint_of(copy, failure_path);
            message += "; last good state (step " + std::to_string(s.step) + ") saved to " +
                       failure_path.string();
          }
        catch (const std::exception &e)
          {
            message += "; could not save the last good state: " + std::string(e.what());
          }
      }
    throw InstabilityError(message);
  }

  namespace
  {
    /// The values of a per-particle array in id order (checkpoints do not depend on the current
    /// memory order of the particles).
    template <typename Out, typename In>
    std::vector<Out>
    in_id_order(const ParticleSystem &system, const std::vector<In> &values)
    {
      std::vector<Out> out(values.size());
      for (std::size_t i = 0; i < values.size(); ++i)
        out[system.id[i]] = static_cast<Out>(values[i]);
      return out;
    }
  } // namespace

  namespace
  {
    std::string
    state_group(const char *kind, std::size_t k, const std::string &name)
    {
      std::string group = std::string(kind) + "/" + std::to_string(k) + "_";
      for (const char c : name)
        group += (c == ' ' || c == '/') ? '_' : c;
      return group + "/";
    }
  } // namespace

  void
  Engine::write_checkpoint(const std::filesystem::path &file) const
  {
    write_checkpoint_of(particles, file);
  }

  void
  Engine::write_checkpoint_of(const ParticleSystem &p, const std::filesystem::path &file) const
  {
    // Written under a temporary name and renamed, so an interrupted write never leaves a truncated
    // checkpoint under the real name. Term and hook states are the current ones (for a failure
    // state, those of the failing step: bonds change rarely, and a restart re-checks them).
    // A write that fails (a full disk, the folder removed) removes its temporary file and leaves
    // the checkpoint already under `file` as it was.
    const std::filesystem::path temporary = file.string() + ".tmp";
    try
      {
        write_checkpoint_contents(p, temporary);
      }
    catch (...)
      {
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        throw;
      }
    std::error_code error;
    std::filesystem::rename(temporary, file, error);
    if (error)
      {
        std::filesystem::remove(temporary, error);
        throw io::Hdf5Error(file.string() + ": cannot rename the written checkpoint into place: " +
                            error.message());
      }
  }

  void
  Engine::write_checkpoint_contents(const ParticleSystem        &p,
                                    const std::filesystem::path &file) const
  {
    {
      io::Hdf5File h5(file, io::Hdf5File::Mode::create);
      h5.write_attribute("format_version", static_cast<std::uint64_t>(checkpoint_format_version));
      h5.write_attribute("step", static_cast<std::uint64_t>(p.step));
      h5.write_attribute("time", p.time);
      h5.write_attribute("seed", static_cast<std::uint64_t>(params.seed));
      h5.write_attribute("time_step", integrator.time_step());
      h5.write_attribute("n_particles", static_cast<std::uint64_t>(p.size()));
      h5.write("x", in_id_order<double>(p, p.x));
      h5.write("y", in_id_order<double>(p, p.y));
      h5.write("z", in_id_order<double>(p, p.z));
      h5.write("vx", in_id_order<double>(p, p.vx));
      h5.write("vy", in_id_order<double>(p, p.vy));
      h5.write("vz", in_id_order<double>(p, p.vz));
      h5.write("force_fixed_point_x", in_id_order<std::int64_t>(p, p.force.fx));
      h5.write("force_fixed_point_y", in_id_order<std::int64_t>(p, p.force.fy));
      h5.write("force_fixed_point_z", in_id_order<std::int64_t>(p, p.force.fz));
      h5.write("image_x", in_id_order<std::int32_t>(p, p.image_x));
      h5.write("image_y", in_id_order<std::int32_t>(p, p.image_y));
      h5.write("image_z", in_id_order<std::int32_t>(p, p.image_z));
      h5.write("species", in_id_order<std::uint8_t>(p, p.species));
      // The last list build (of the live state only: a failure state is older than it).
      if (&p == &particles && list && !last_build.x.empty())
        {
          h5.write("list_build/x", last_build.x);
          h5.write("list_build/y", last_build.y);
          h5.write("list_build/z", last_build.z);
          h5.write("list_build/time", std::vector<double>{last_build.time});
        }
      for (std::size_t k = 0; k < terms.size(); ++k)
        terms[k]->write_state(h5, state_group("terms", k, terms[k]->name()));
      for (std::size_t k = 0; k < attached_plugins.size(); ++k)
        attached_plugins[k]->write_state(h5, state_group("hooks", k, attached_plugins[k]->name()));
      h5.close();
    }
  }

  void
  Engine::read_checkpoint(const std::filesystem::path &file)
  {
    io::Hdf5File        h5(file, io::Hdf5File::Mode::read);
    const std::uint64_t format =
        h5.has_attribute("format_version") ? h5.read_uint_attribute("format_version") : 0;
    if (format != checkpoint_format_version)
      throw io::Hdf5Error(
          file.string() + ": checkpoint format " + std::to_string(format) +
          (format < checkpoint_format_version ? " (an older cellmech)" : " (a newer cellmech)") +
          ", this cellmech reads format " + std::to_string(checkpoint_format_version) +
          "; start the run afresh");
    const auto n = h5.read_uint_attribute("n_particles");
    if (n != particles.size())
      throw std::runtime_error(file.string() + ": checkpoint holds " + std::to_string(n) +
                               " particles, the scene " + std::to_string(particles.size()));
    if (h5.read_uint_attribute("seed") != params.seed ||
        h5.read_double_attribute("time_step") != integrator.time_step())
      throw std::runtime_error(file.string() +
                               ": checkpoint was written with another seed or time step");
    // Back to id order (index = id), where the checkpoint's arrays fit directly.
    particles.permute(std::vector<std::uint32_t>(particles.index_of_id));
    const auto species = h5.read<std::uint8_t>("species");
    if (!std::equal(species.begin(), species.end(), particles.species.begin()))
      throw std::runtime_error(file.string() + ": checkpoint species do not match the scene");
    particles.step = h5.read_uint_attribute("step");
    particles.time = h5.read_double_attribute("time");
    particles.x    = h5.read<double>("x");
    particles.y    = h5.read<double>("y");
    particles.z    = h5.read<double>("z");
    particles.vx   = h5.read<double>("vx");
    particles.vy   = h5.read<double>("vy");
    particles.vz   = h5.read<double>("vz");
    const auto ix  = h5.read<std::int32_t>("image_x");
    const auto iy  = h5.read<std::int32_t>("image_y");
    const auto iz  = h5.read<std::int32_t>("image_z");
    particles.image_x.assign(ix.begin(), ix.end());
    particles.image_y.assign(iy.begin(), iy.end());
    particles.image_z.assign(iz.begin(), iz.end());
    for (std::size_t k = 0; k < terms.size(); ++k)
      terms[k]->read_state(h5, state_group("terms", k, terms[k]->name()));
    for (std::size_t k = 0; k < attached_plugins.size(); ++k)
      attached_plugins[k]->read_state(h5, state_group("hooks", k, attached_plugins[k]->name()));
    // Set up lists and kernel state, then restore the exact forces of the checkpointed step (the
    // next half kick uses them, and the predicted velocities depend on them). The plugins' setup
    // hooks ran before the checkpoint and are not repeated: some act (an assembly shrinks its
    // bonds, a rupture check breaks bonds), which would change the restored state.
    // The neighbour list as the run had it (a checkpoint of an older version has none: then one
    // built now, which changes only the summation order of energies and virials).
    std::optional<ListBuild> build;
    if (h5.has("list_build/x"))
      {
        build.emplace();
        build->x    = h5.read<double>("list_build/x");
        build->y    = h5.read<double>("list_build/y");
        build->z    = h5.read<double>("list_build/z");
        build->time = h5.read<double>("list_build/time").at(0);
        if (build->x.size() != n || build->y.size() != n || build->z.size() != n)
          throw std::runtime_error(file.string() + ": list_build: not one position a particle");
      }
    prepare(nullptr, build ? &*build : nullptr);
    poll_stop_requests();
    const auto fx = h5.read<std::int64_t>("force_fixed_point_x");
    const auto fy = h5.read<std::int64_t>("force_fixed_point_y");
    const auto fz = h5.read<std::int64_t>("force_fixed_point_z");
    for (std::size_t i = 0; i < particles.size(); ++i)
      {
        const auto id         = particles.id[i];
        particles.force.fx[i] = fx[id];
        particles.force.fy[i] = fy[id];
        particles.force.fz[i] = fz[id];
      }
    for (auto &b : bodies)
      b.record_load(particles, particles.time);
    take_snapshot();
  }

  std::size_t
  Engine::memory_bytes() const
  {
    const ParticleSystem &p = particles;
    std::size_t           bytes =
        (p.x.capacity() + p.y.capacity() + p.z.capacity() + p.vx.capacity() + p.vy.capacity() +
         p.vz.capacity()) *
            sizeof(double) +
        (p.image_x.capacity() + p.image_y.capacity() + p.image_z.capacity()) * sizeof(int) +
        p.species.capacity() + p.mobility.capacity() +
        (p.force.fx.capacity() + p.force.fy.capacity() + p.force.fz.capacity()) *
            sizeof(std::int64_t);
    bytes +=
        (kernel_state.positions.capacity() + kernel_state.velocities.capacity()) * sizeof(float);
    bytes += (p.id.capacity() + p.index_of_id.capacity()) * sizeof(std::uint32_t);
    if (list)
      bytes += list->memory_bytes();
    const Snapshot &s = *snapshot;
    bytes += (s.x.capacity() * 6) * sizeof(double) + (s.fx.capacity() * 3) * sizeof(std::int64_t) +
             (s.ix.capacity() * 3) * sizeof(int) + s.id.capacity() * sizeof(std::uint32_t);
    return bytes;
  }
} // namespace cellmech::particles
