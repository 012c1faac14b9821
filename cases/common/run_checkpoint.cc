#include "cases/common/run_checkpoint.h"

#include "cases/common/errors.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene.h"
#include "particles/io/hdf5_file.h"

#include <deal.II/base/parameter_handler.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace cellmech
{
  namespace
  {
    volatile std::sig_atomic_t stop_signal = 0;

    extern "C" void
    on_stop_signal(int signal)
    {
      stop_signal = signal;
      std::signal(signal, SIG_DFL);
    }

    const char *const manifest_header = "cellmech checkpoint 1";

    using particles::io::Hdf5File;

    /// Strings as one byte dataset, each followed by a NUL (none contains one).
    void
    write_strings(Hdf5File &h5, const std::string &name, const std::vector<std::string> &strings)
    {
      std::vector<std::uint8_t> bytes;
      for (const auto &s : strings)
        {
          bytes.insert(bytes.end(), s.begin(), s.end());
          bytes.push_back(0);
        }
      h5.write(name, bytes);
    }

    std::vector<std::string>
    read_strings(const Hdf5File &h5, const std::string &name)
    {
      std::vector<std::string> strings;
      std::string              current;
      for (const auto b : h5.read<std::uint8_t>(name))
        if (b == 0)
          strings.push_back(std::exchange(current, {}));
        else
          current += static_cast<char>(b);
      return strings;
    }

    template <typename Value>
    std::vector<std::string>
    keys_of(const std::map<std::string, Value> &map)
    {
      std::vector<std::string> keys;
      for (const auto &entry : map)
        keys.push_back(entry.first);
      return keys;
    }

    std::optional<unsigned long long>
    environment_count(const char *name)
    {
      const char *value = std::getenv(name);
      if (!value || !*value)
        return std::nullopt;
      return std::stoull(value);
    }

    std::string
    read_text(const std::filesystem::path &path)
    {
      std::ifstream      in(path, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }
  } // namespace


  void
  install_stop_signal_handlers()
  {
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
  }


  int
  requested_stop_signal()
  {
    return stop_signal;
  }


  RunInterrupted::RunInterrupted(const int                signal,
                                 const unsigned long long step,
                                 const std::string       &phase)
      : std::runtime_error(std::string(signal == SIGTERM ? "SIGTERM" : "SIGINT") +
                           ": interrupted at step " + std::to_string(step) + " (" + phase + ")")
      , signal(signal)
      , step(step)
  {
  }


  void
  CheckpointSettings::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    prm.declare_entry("Checkpoint interval",
                      "0",
                      dealii::Patterns::Integer(0),
                      "[steps] Steps between two checkpoints inside a phase, which `cellmech run "
                      "--resume DIR` continues from (0: by wall time only). A checkpoint is also "
                      "written at the end of every phase and when SIGINT or SIGTERM stops the "
                      "run.");
    prm.declare_entry("Checkpoint wall interval",
                      "300",
                      dealii::Patterns::Double(0.0),
                      "[s] Wall-clock seconds between two checkpoints inside a phase (0: by "
                      "steps only).");
    prm.leave_subsection();
  }


  void
  CheckpointSettings::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    step_interval = static_cast<unsigned long long>(prm.get_integer("Checkpoint interval"));
    wall_interval = prm.get_double("Checkpoint wall interval");
    prm.leave_subsection();
  }


  std::string
  physics_parameters(const dealii::ParameterHandler &prm)
  {
    std::string            text;
    const ParameterCatalog catalog(prm);
    for (const ParameterInfo &info : catalog.parameters())
      if (!(info.path.size() > 1 && info.path.front() == "Output"))
        text += join_parameter_path(info.path) + " = " + info.value + "\n";
    return text;
  }


  struct RunCheckpoint::Variable
  {
    std::function<std::vector<double>()>             get;
    std::function<void(const std::vector<double> &)> set;
  };


  /// One snapshot: where the run was and what it had.
  struct RunCheckpoint::Snapshot
  {
    unsigned int                               phase       = 0;
    bool                                       ended       = false;
    unsigned long long                         phase_steps = 0; ///< done in the phase
    unsigned long long                         run_steps   = 0; ///< before the phase
    std::optional<std::string>                 stop_reason;     ///< an ended phase's
    std::map<std::string, std::vector<double>> variables;
    ResultSink::Snapshot                       sink;
  };


  /// The complete snapshots: phase k's end, and the newest one inside the current phase.
  struct RunCheckpoint::Manifest
  {
    std::vector<std::string>   ended;
    std::optional<std::string> current;

    std::string
    text() const
    {
      std::string t = std::string(manifest_header) + "\n";
      for (std::size_t k = 0; k < ended.size(); ++k)
        t += "ended " + std::to_string(k) + " " + ended[k] + "\n";
      if (current)
        t += "current " + *current + "\n";
      return t;
    }

    static Manifest
    parse(const std::filesystem::path &file)
    {
      std::istringstream in(read_text(file));
      std::string        line;
      if (!std::getline(in, line) || line != manifest_header)
        throw InputError::at(file.string(), 1, "", "not a cellmech checkpoint manifest");
      Manifest     m;
      unsigned int number = 1;
      while (std::getline(in, line))
        {
          ++number;
          std::istringstream words(line);
          std::string        kind, name;
          std::size_t        k = 0;
          words >> kind;
          if (kind == "ended" && (words >> k >> name) && k == m.ended.size())
            m.ended.push_back(name);
          else if (kind == "current" && (words >> name) && !m.current)
            m.current = name;
          else
            throw InputError::at(file.string(), number, "", "damaged manifest line '" + line + "'");
        }
      return m;
    }
  };


  RunCheckpoint::Tracked::Tracked(RunCheckpoint *owner, std::string name)
      : owner(owner)
      , name(std::move(name))
  {
  }

  RunCheckpoint::Tracked::Tracked(Tracked &&other) noexcept
      : owner(std::exchange(other.owner, nullptr))
      , name(std::move(other.name))
  {
  }

  RunCheckpoint::Tracked &
  RunCheckpoint::Tracked::operator=(Tracked &&other) noexcept
  {
    if (this != &other)
      {
        if (owner)
          owner->untrack(name);
        owner = std::exchange(other.owner, nullptr);
        name  = std::move(other.name);
      }
    return *this;
  }

  RunCheckpoint::Tracked::~Tracked()
  {
    if (owner)
      owner->untrack(name);
  }


  RunCheckpoint::RunCheckpoint(std::filesystem::path     output,
                               const CheckpointSettings &settings,
                               const std::string        &physics,
                               const bool                resume,
                               ResultSink               &results)
      : folder(std::move(output) / "checkpoint")
      , settings(settings)
      , results(results)
      , resumed(resume)
      , manifest(std::make_unique<Manifest>())
      , last_write(std::chrono::steady_clock::now())
      , test_stop_at_step(environment_count("CELLMECH_TEST_STOP_AT_STEP"))
  {
    // CELLMECH_TEST_KILL_IN_CHECKPOINT=N:STAGE: SIGKILL in the N-th snapshot a fresh run (not a
    // resumed one) writes (from 1), after STAGE: 1 the state's files, 2 the run file, 3 the new
    // manifest's temporary file. For the tests of a write that does not complete.
    if (const char *kill = std::getenv("CELLMECH_TEST_KILL_IN_CHECKPOINT"); kill && *kill)
      {
        const std::string spec(kill);
        test_kill =
            std::make_pair(static_cast<unsigned>(std::stoul(spec.substr(0, spec.find(':')))),
                           std::stoi(spec.substr(spec.find(':') + 1)));
      }

    const auto manifest_file = folder / "manifest";
    const auto scene_file    = folder / "scene.txt";
    if (resume)
      {
        if (!std::filesystem::exists(manifest_file))
          throw InputError::at(folder.parent_path().string(),
                               0,
                               "",
                               "--resume: no checkpoint to continue from (" +
                                   manifest_file.string() + " does not exist)");
        // The first parameter whose value differs: a resume with other physics is another run.
        std::istringstream before(read_text(scene_file)), now(physics);
        std::string        line_before, line_now;
        while (true)
          {
            const bool more_before = static_cast<bool>(std::getline(before, line_before));
            const bool more_now    = static_cast<bool>(std::getline(now, line_now));
            if (!more_before && !more_now)
              break;
            if (more_before && more_now && line_before == line_now)
              continue;
            const std::string &line     = more_now ? line_now : line_before;
            const std::string  path     = line.substr(0, line.find(" = "));
            const auto         value_of = [&path](const std::string &l, bool present) {
              return present && l.rfind(path + " = ", 0) == 0
                                 ? "'" + l.substr(path.size() + 3) + "'"
                                 : std::string("(not in that scene)");
            };
            throw InputError::at(folder.parent_path().string(),
                                 0,
                                 path,
                                 "--resume: the scene changed since the checkpoint (was " +
                                     value_of(line_before, more_before) + ", now " +
                                     value_of(line_now, more_now) +
                                     "); only Output parameters may change on a resume");
          }
        restored = std::make_unique<Manifest>(Manifest::parse(manifest_file));
      }
    else
      {
        std::error_code error;
        std::filesystem::remove_all(folder, error);
        std::filesystem::create_directories(folder, error);
        if (error)
          throw InputError::at(folder.string(), 0, "", "cannot create: " + error.message());
        write_file_atomically(scene_file, physics);
        // No snapshot yet: a resume starts from the beginning.
        commit_manifest();
      }
  }


  RunCheckpoint::RunCheckpoint(ResultSink &results)
      : results(results)
      , active(false)
      , manifest(std::make_unique<Manifest>())
  {
  }


  RunCheckpoint::~RunCheckpoint() = default;


  void
  RunCheckpoint::set_state(StateFiles write, StateFiles read)
  {
    write_state = std::move(write);
    read_state  = std::move(read);
  }


  void
  RunCheckpoint::set_engine(particles::Engine &engine)
  {
    set_state(
        [&engine](const std::filesystem::path &prefix) {
          engine.write_checkpoint(prefix.string() + "_particles.h5");
        },
        [&engine](const std::filesystem::path &prefix) {
          engine.read_checkpoint(prefix.string() + "_particles.h5");
        });
  }


  void
  RunCheckpoint::add_variable(const std::string &name, Variable variable)
  {
    if (name.empty() || name.find('/') != std::string::npos)
      throw std::logic_error("RunCheckpoint::track: '" + name + "' is no variable name");
    if (!variables.emplace(name, std::move(variable)).second)
      throw std::logic_error("RunCheckpoint::track: '" + name + "' is tracked already");
  }


  RunCheckpoint::Tracked
  RunCheckpoint::track(const std::string &name, double &value)
  {
    if (!active)
      return {};
    add_variable(name,
                 {[&value] { return std::vector<double>{value}; },
                  [&value](const std::vector<double> &v) { value = v.at(0); }});
    return Tracked(this, name);
  }


  RunCheckpoint::Tracked
  RunCheckpoint::track(const std::string &name, std::vector<double> &values)
  {
    if (!active)
      return {};
    add_variable(
        name,
        {[&values] { return values; }, [&values](const std::vector<double> &v) { values = v; }});
    return Tracked(this, name);
  }


  RunCheckpoint::Tracked
  RunCheckpoint::track(const std::string &name, unsigned long long &value)
  {
    if (!active)
      return {};
    // Counts up to 2^53 are exact as doubles.
    add_variable(name,
                 {[&value] { return std::vector<double>{static_cast<double>(value)}; },
                  [&value](const std::vector<double> &v) {
                    value = static_cast<unsigned long long>(v.at(0));
                  }});
    return Tracked(this, name);
  }


  RunCheckpoint::Tracked
  RunCheckpoint::track(const std::string                               &name,
                       std::function<std::vector<double>()>             get,
                       std::function<void(const std::vector<double> &)> set)
  {
    if (!active)
      return {};
    add_variable(name, {std::move(get), std::move(set)});
    return Tracked(this, name);
  }


  void
  RunCheckpoint::untrack(const std::string &name)
  {
    variables.erase(name);
  }


  void
  RunCheckpoint::check_test_kill(const int stage) const
  {
    if (test_kill && !resumed && test_kill->first == snapshots_taken && test_kill->second == stage)
      std::raise(SIGKILL);
  }


  void
  RunCheckpoint::write_snapshot(const std::string &name, const Snapshot &record)
  {
    if (!write_state)
      throw std::logic_error("RunCheckpoint: a phase began before the run's state was set");
    ++snapshots_taken;
    const std::filesystem::path prefix = folder / name;
    // Files of an older snapshot of that name (a write that was killed) are not in the manifest.
    remove_snapshot_files(name);
    write_state(prefix);
    check_test_kill(1);
    const std::filesystem::path run_file = prefix.string() + "_run.h5";
    {
      Hdf5File h5(run_file.string() + ".tmp", Hdf5File::Mode::create);
      h5.write("position",
               std::vector<std::uint64_t>{
                   record.phase, record.ended, record.phase_steps, record.run_steps});
      write_strings(h5,
                    "phase_stop_reason",
                    record.stop_reason ? std::vector<std::string>{*record.stop_reason}
                                       : std::vector<std::string>{});
      write_strings(h5, "variables/names", keys_of(record.variables));
      for (const auto &[variable, values] : record.variables)
        h5.write("variables/values/" + variable, values);
      const ResultSink::Snapshot &s = record.sink;
      write_strings(h5, "sink/number_names", keys_of(s.numbers));
      std::vector<double> numbers;
      for (const auto &entry : s.numbers)
        numbers.push_back(entry.second);
      h5.write("sink/number_values", numbers);
      write_strings(h5, "sink/text_names", keys_of(s.texts));
      std::vector<std::string> texts;
      for (const auto &entry : s.texts)
        texts.push_back(entry.second);
      write_strings(h5, "sink/text_values", texts);
      write_strings(h5, "sink/headlines", s.headlines);
      h5.write("sink/counts", std::vector<std::uint64_t>{s.steps, s.particles});
      write_strings(h5, "sink/stop_reason", {s.stop_reason});
      write_strings(h5, "sink/table_names", keys_of(s.open_tables));
      std::vector<std::string> tables;
      for (const auto &entry : s.open_tables)
        tables.push_back(entry.second);
      write_strings(h5, "sink/table_texts", tables);
    }
    std::filesystem::rename(run_file.string() + ".tmp", run_file);
    check_test_kill(2);
  }


  void
  RunCheckpoint::read_snapshot(const std::string &name, Snapshot &record)
  {
    const std::filesystem::path prefix = folder / name;
    read_state(prefix);
    Hdf5File   h5(prefix.string() + "_run.h5", Hdf5File::Mode::read);
    const auto position = h5.read<std::uint64_t>("position");
    record.phase        = static_cast<unsigned int>(position.at(0));
    record.ended        = position.at(1) != 0;
    record.phase_steps  = position.at(2);
    record.run_steps    = position.at(3);
    const auto reason   = read_strings(h5, "phase_stop_reason");
    if (!reason.empty())
      record.stop_reason = reason.front();

    const auto names = read_strings(h5, "variables/names");
    if (names != keys_of(variables))
      {
        std::string listed;
        for (const auto &n : names)
          listed += " " + n;
        throw std::runtime_error(h5.path().string() + ": the checkpoint's case variables (" +
                                 listed + " ) are not those of the resumed run at this point");
      }
    for (const auto &n : names)
      variables.at(n).set(h5.read<double>("variables/values/" + n));

    ResultSink::Snapshot s;
    const auto           number_names  = read_strings(h5, "sink/number_names");
    const auto           number_values = h5.read<double>("sink/number_values");
    for (std::size_t k = 0; k < number_names.size(); ++k)
      s.numbers[number_names[k]] = number_values.at(k);
    const auto text_names  = read_strings(h5, "sink/text_names");
    const auto text_values = read_strings(h5, "sink/text_values");
    for (std::size_t k = 0; k < text_names.size(); ++k)
      s.texts[text_names[k]] = text_values.at(k);
    s.headlines            = read_strings(h5, "sink/headlines");
    const auto counts      = h5.read<std::uint64_t>("sink/counts");
    s.steps                = counts.at(0);
    s.particles            = counts.at(1);
    s.stop_reason          = read_strings(h5, "sink/stop_reason").at(0);
    const auto table_names = read_strings(h5, "sink/table_names");
    const auto table_texts = read_strings(h5, "sink/table_texts");
    for (std::size_t k = 0; k < table_names.size(); ++k)
      s.open_tables[table_names[k]] = table_texts.at(k);
    results.restore(s);
  }


  void
  RunCheckpoint::commit_manifest()
  {
    const auto file      = folder / "manifest";
    const auto temporary = folder / "manifest.tmp";
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      out << manifest->text();
      out.close();
      if (!out)
        throw RunFailure("cannot write " + temporary.string());
    }
    check_test_kill(3);
    std::filesystem::rename(temporary, file);
  }


  void
  RunCheckpoint::remove_snapshot_files(const std::string &name) const
  {
    std::error_code ignored;
    for (const auto &entry : std::filesystem::directory_iterator(folder, ignored))
      if (entry.path().filename().string().rfind(name + "_", 0) == 0)
        std::filesystem::remove(entry.path(), ignored);
  }


  void
  RunCheckpoint::after_step(const std::string &phase, const unsigned long long done)
  {
    // A coupled run calls this once a window: count the steps, not the calls.
    const bool passed = test_stop_at_step && steps_taken < *test_stop_at_step &&
                        steps_taken + (done - phase_steps_seen) >= *test_stop_at_step;
    steps_taken += done - phase_steps_seen;
    phase_steps_seen = done;
    if (passed)
      stop_signal = SIGINT;
    const int  signal = requested_stop_signal();
    const auto now    = std::chrono::steady_clock::now();
    const bool due =
        signal != 0 || (settings.step_interval > 0 && done % settings.step_interval == 0) ||
        (settings.wall_interval > 0 &&
         std::chrono::duration<double>(now - last_write).count() >= settings.wall_interval);
    if (!due)
      return;

    Snapshot record;
    record.phase       = next_phase - 1;
    record.phase_steps = done;
    record.run_steps   = run_steps;
    for (const auto &[name, variable] : variables)
      record.variables[name] = variable.get();
    record.sink = results.snapshot();
    // A new name: the previous snapshot stays until the manifest names this one.
    const std::string name     = "step_" + std::to_string(run_steps + done);
    const auto        previous = manifest->current;
    write_snapshot(name, record);
    manifest->current = name;
    commit_manifest();
    if (previous && *previous != name)
      remove_snapshot_files(*previous);
    last_write = std::chrono::steady_clock::now();
    if (signal != 0)
      throw RunInterrupted(signal, run_steps + done, phase);
  }


  particles::Engine::RunResult
  RunCheckpoint::run_phase(const std::string       &name,
                           const unsigned long long max_steps,
                           const PhaseRunner       &runner)
  {
    if (!active)
      return runner(0, max_steps, [](unsigned long long) {});
    const unsigned int phase = next_phase++;
    Snapshot           record;
    unsigned long long done = 0;
    if (restored && phase < restored->ended.size())
      {
        // Finished before the interruption: its end, without a step.
        read_snapshot(restored->ended[phase], record);
        if (record.phase != phase || !record.ended)
          throw std::runtime_error(restored->ended[phase] + ": not the end of phase " +
                                   std::to_string(phase));
        manifest->ended.push_back(restored->ended[phase]);
        run_steps += record.phase_steps;
        return {record.phase_steps, record.stop_reason};
      }
    if (restored && restored->current)
      {
        // The phase the run was interrupted in: from its newest snapshot on.
        read_snapshot(*restored->current, record);
        if (record.phase != phase)
          throw std::runtime_error(*restored->current + ": a snapshot of phase " +
                                   std::to_string(record.phase) + ", not of phase " +
                                   std::to_string(phase) + " (" + name + ")");
        manifest->current = restored->current;
        done              = record.phase_steps;
      }
    restored.reset();

    phase_steps_seen = done;
    auto result =
        runner(done, max_steps, [&](unsigned long long steps) { after_step(name, steps); });
    result.steps += done;

    Snapshot end;
    end.phase       = phase;
    end.ended       = true;
    end.phase_steps = result.steps;
    end.run_steps   = run_steps;
    end.stop_reason = result.stop_reason;
    for (const auto &[variable, value] : variables)
      end.variables[variable] = value.get();
    end.sink                   = results.snapshot();
    const std::string end_name = "phase_" + std::to_string(phase);
    write_snapshot(end_name, end);
    const auto previous = manifest->current;
    manifest->ended.push_back(end_name);
    manifest->current.reset();
    commit_manifest();
    if (previous)
      remove_snapshot_files(*previous);
    run_steps += result.steps;
    last_write = std::chrono::steady_clock::now();
    return result;
  }


  RunCheckpoint::Tracked
  track(RunCheckpoint                                   *checkpoint,
        const std::string                               &name,
        std::function<std::vector<double>()>             get,
        std::function<void(const std::vector<double> &)> set)
  {
    return checkpoint ? checkpoint->track(name, std::move(get), std::move(set))
                      : RunCheckpoint::Tracked();
  }


  std::vector<RunCheckpoint::Tracked>
  track(RunCheckpoint                                                    *checkpoint,
        const std::vector<std::pair<std::string, std::vector<double> *>> &series)
  {
    std::vector<RunCheckpoint::Tracked> handles;
    for (const auto &[name, values] : series)
      handles.push_back(track(checkpoint, name, *values));
    return handles;
  }


  particles::Engine::RunResult
  run_phase(RunCheckpoint                    *checkpoint,
            const std::string                &name,
            const unsigned long long          max_steps,
            const RunCheckpoint::PhaseRunner &runner)
  {
    return checkpoint ? checkpoint->run_phase(name, max_steps, runner)
                      : runner(0, max_steps, [](unsigned long long) {});
  }


  void
  RunCheckpoint::finish()
  {
    if (!active)
      return;
    std::error_code ignored;
    std::filesystem::remove_all(folder, ignored);
  }
} // namespace cellmech
