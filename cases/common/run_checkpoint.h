#pragma once
// Checkpoints that `cellmech run SCENE --resume DIR` continues an interrupted run from
// (docs/reliability.md, "Resume").
//
// A run is its case's code with phases in it (an Engine::run, or a coupled run's windows). At the
// end of every phase, every `Output/Checkpoint interval` steps or wall seconds inside one, and
// when SIGINT or SIGTERM asks the run to stop, the checkpoint keeps a snapshot: the simulation's
// state (particles, bodies, topology, terms and plugins, the step that keys the random streams;
// a coupled run's finite-element state), the ResultSink (results, headlines, the rows of the
// open CSV tables) and the case's own variables that its steps change (sampled series, the
// values a plateau check compares with), registered with track().
//
// A resumed run runs the case's code again from the start. A phase the interrupted run had
// finished is not stepped: its end snapshot is read back. The phase it was in is read back from
// its newest snapshot and continued. The code between phases depends only on that state, so it
// does what it did the first time, and the resumed run's files are those of the uninterrupted
// run.
//
// Files, in DIR/checkpoint/: `manifest` (the complete snapshots; written last, renamed into
// place), `scene.txt` (the scene's physics parameters, compared on resume) and per snapshot
// <name>_*.h5 (the state's files, then <name>_run.h5). A snapshot's files are removed only once
// a manifest without it is in place, so a run killed at any point (kill -9 in the middle of a
// write) leaves a manifest whose snapshots are complete.

#include "particles/engine.h"

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech
{
  class ResultSink;

  /// SIGINT and SIGTERM only set a flag (async-signal-safe) and restore the default action, so
  /// that a second Ctrl-C ends the program at once; the flag is polled at step boundaries.
  void
  install_stop_signal_handlers();

  /// The signal that asked the run to stop (0: none).
  int
  requested_stop_signal();

  /// What a run stopped on request throws once its checkpoint is written; the program exits
  /// with 128 + signal.
  class RunInterrupted : public std::runtime_error
  {
  public:
    RunInterrupted(int signal, unsigned long long step, const std::string &phase);
    int                signal;
    unsigned long long step; ///< steps of the run done
  };

  /// `Output/Checkpoint interval` and `Output/Checkpoint wall interval`, which the program
  /// declares for every case (they change no result, so a resume may change them).
  struct CheckpointSettings
  {
    unsigned long long step_interval = 0;
    double             wall_interval = 300;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// The physics parameters of a resolved scene, one "Section/Name = value" a line: every entry
  /// but those of the top-level subsection `Output`, which change only what is written.
  std::string
  physics_parameters(const dealii::ParameterHandler &prm);

  class RunCheckpoint
  {
  public:
    /// `physics`: physics_parameters() of the scene. With `resume`, the folder's checkpoint is
    /// read: InputError if there is none, or if its scene's physics differs from this one (the
    /// first changed parameter named). Without, an old checkpoint folder is removed.
    RunCheckpoint(std::filesystem::path     output,
                  const CheckpointSettings &settings,
                  const std::string        &physics,
                  bool                      resume,
                  ResultSink               &results);
    /// Checkpoints off (a run started by an MPI launcher: the ranks would write one folder
    /// together): phases just run, track() keeps nothing.
    explicit RunCheckpoint(ResultSink &results);
    ~RunCheckpoint();
    RunCheckpoint(const RunCheckpoint &) = delete;
    RunCheckpoint &
    operator=(const RunCheckpoint &) = delete;

    /// Writes or reads the simulation's whole state as files named `prefix` + "_<what>.h5".
    using StateFiles = std::function<void(const std::filesystem::path &prefix)>;
    /// What the snapshots hold of the simulation (an engine; a coupled run's driver): set before
    /// the first phase, replaced when the run's state grows (a coupled run's continuum).
    void
    set_state(StateFiles write, StateFiles read);
    /// The state of this engine: prefix_particles.h5.
    void
    set_engine(particles::Engine &engine);

    /// A case variable in the snapshots while the returned handle lives (a sampled series, the
    /// value a check compares with). Names are unique among the live ones.
    class Tracked
    {
    public:
      Tracked() = default;
      Tracked(RunCheckpoint *owner, std::string name);
      Tracked(Tracked &&other) noexcept;
      Tracked &
      operator=(Tracked &&other) noexcept;
      ~Tracked();

    private:
      RunCheckpoint *owner = nullptr;
      std::string    name;
    };
    [[nodiscard]] Tracked
    track(const std::string &name, double &value);
    [[nodiscard]] Tracked
    track(const std::string &name, std::vector<double> &values);
    [[nodiscard]] Tracked
    track(const std::string &name, unsigned long long &value);
    /// Anything else, as the numbers `get` gives and `set` takes back.
    [[nodiscard]] Tracked
    track(const std::string                               &name,
          std::function<std::vector<double>()>             get,
          std::function<void(const std::vector<double> &)> set);

    /// Called by a phase's runner after every step (or window) with the phase's steps so far.
    using StepHook = std::function<void(unsigned long long steps)>;
    /// Runs the phase on from step `done` (0, or where a resumed run continues) up to
    /// `max_steps`, calling the hook; returns the steps it took itself.
    using PhaseRunner = std::function<particles::Engine::RunResult(unsigned long long done,
                                                                   unsigned long long max_steps,
                                                                   const StepHook    &hook)>;
    /// One phase of up to `max_steps` steps: run (checkpoints along it, an interruption ends it
    /// with RunInterrupted), continued from the snapshot it was interrupted at, or, when the
    /// resumed run had finished it, read back from its end without a step.
    particles::Engine::RunResult
    run_phase(const std::string &name, unsigned long long max_steps, const PhaseRunner &runner);

    /// The run succeeded: the checkpoint folder goes.
    void
    finish();

    /// Whether this run continues an interrupted one.
    bool
    resuming() const
    {
      return resumed;
    }

  private:
    struct Variable;
    struct Snapshot;
    struct Manifest;

    void
    untrack(const std::string &name);
    void
    add_variable(const std::string &name, Variable variable);
    void
    write_snapshot(const std::string &name, const Snapshot &record);
    void
    read_snapshot(const std::string &name, Snapshot &record);
    void
    commit_manifest();
    void
    remove_snapshot_files(const std::string &name) const;
    void
    after_step(const std::string &phase, unsigned long long done);
    void
    check_test_kill(int stage) const;

    std::filesystem::path                   folder; ///< DIR/checkpoint
    CheckpointSettings                      settings;
    ResultSink                             &results;
    bool                                    resumed = false;
    bool                                    active  = true;
    StateFiles                              write_state, read_state;
    std::map<std::string, Variable>         variables;
    std::unique_ptr<Manifest>               manifest;
    std::unique_ptr<Manifest>               restored; ///< what the resumed run had done
    unsigned int                            next_phase       = 0;
    unsigned long long                      run_steps        = 0; ///< steps of finished phases
    unsigned long long                      steps_taken      = 0; ///< steps this process took
    unsigned long long                      phase_steps_seen = 0; ///< by after_step, this phase
    unsigned int                            snapshots_taken  = 0;
    std::chrono::steady_clock::time_point   last_write;
    std::optional<unsigned long long>       test_stop_at_step;
    std::optional<std::pair<unsigned, int>> test_kill; ///< snapshot number, stage
  };

  /// `checkpoint`->track(), or a handle to nothing without a checkpoint.
  template <typename Value>
  [[nodiscard]] RunCheckpoint::Tracked
  track(RunCheckpoint *checkpoint, const std::string &name, Value &value)
  {
    return checkpoint ? checkpoint->track(name, value) : RunCheckpoint::Tracked();
  }

  /// `checkpoint`->track() of anything, or a handle to nothing without a checkpoint.
  [[nodiscard]] RunCheckpoint::Tracked
  track(RunCheckpoint                                   *checkpoint,
        const std::string                               &name,
        std::function<std::vector<double>()>             get,
        std::function<void(const std::vector<double> &)> set);

  /// Several series at once.
  [[nodiscard]] std::vector<RunCheckpoint::Tracked>
  track(RunCheckpoint                                                    *checkpoint,
        const std::vector<std::pair<std::string, std::vector<double> *>> &series);

  /// `checkpoint`->run_phase(), or the runner from step 0 without a checkpoint.
  particles::Engine::RunResult
  run_phase(RunCheckpoint                    *checkpoint,
            const std::string                &name,
            unsigned long long                max_steps,
            const RunCheckpoint::PhaseRunner &runner);
} // namespace cellmech
