// A test-only experiment, `cli_probe`: a few parameters in nested subsections (a bounded integer, a
// selection, a double with a unit), one CSV time series and a handful of results. The CLI tests run
// the `cellmech` machinery with it, independently of any physics.

#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

namespace cellmech
{
  namespace
  {
    class ProbeExperiment : public Experiment
    {
    public:
      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        prm.enter_subsection("Probe");
        {
          prm.declare_entry(
              "Radius", "2.5", dealii::Patterns::Double(0.), "[um] Radius of the probe tip.");
          prm.declare_entry(
              "Steps", "10", dealii::Patterns::Integer(1, 1000), "[1] Number of loading steps.");
          prm.enter_subsection("Loading");
          {
            prm.declare_entry("Mode",
                              "ramp",
                              dealii::Patterns::Selection("ramp|sine"),
                              "Shape of the force history: a linear ramp or one sine period.");
            prm.declare_entry("Amplitude", "1", dealii::Patterns::Double(), "[nN] Peak force.");
          }
          prm.leave_subsection();
        }
        prm.leave_subsection();

        prm.enter_subsection("Testing");
        {
          prm.declare_entry("Fail at step",
                            "0",
                            dealii::Patterns::Integer(0),
                            "Throw a RunFailure at this step (0: never), after the time series "
                            "has been started, to test that a failed run leaves no results.");
          prm.declare_entry("Step delay",
                            "0",
                            dealii::Patterns::Double(0.0),
                            "[s] Wall time each step takes, for a test that signals a run "
                            "while it runs.");
          prm.declare_entry("Remove output at step",
                            "0",
                            dealii::Patterns::Integer(0),
                            "Remove the whole output folder at this step (0: never), as a user "
                            "deleting it during a run would (docs/reliability.md).");
        }
        prm.leave_subsection();
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        prm.enter_subsection("Probe");
        radius = prm.get_double("Radius");
        steps  = static_cast<unsigned int>(prm.get_integer("Steps"));
        prm.enter_subsection("Loading");
        sine      = (prm.get("Mode") == "sine");
        amplitude = prm.get_double("Amplitude");
        prm.leave_subsection();
        prm.leave_subsection();
        prm.enter_subsection("Testing");
        fail_at_step          = static_cast<unsigned int>(prm.get_integer("Fail at step"));
        step_delay            = prm.get_double("Step delay");
        remove_output_at_step = static_cast<unsigned int>(prm.get_integer("Remove output at step"));
        prm.leave_subsection();

        // Individually valid, jointly impossible: the kind of check parse_parameters() exists for.
        if (sine && steps < 4)
          throw InputError("Probe/Steps: a sine history needs at least 4 steps, got " +
                           std::to_string(steps));
      }

      void
      run(RunContext &context) override
      {
        dealii::TimerOutput::Scope timing(context.timer, "probe loop");

        CsvTable history = context.results.open_csv("probe.csv", {"step", "time", "force_nN"});
        double   work = 0, peak = 0;
        // One phase of the run's checkpoints (cases/common/run_checkpoint.h), so that the
        // command line's resume, signals and sweep resume are tested without physics: the
        // probe's state is its two sums and the step.
        RunCheckpoint *checkpoint = context.checkpoint;
        if (checkpoint)
          checkpoint->set_state([](const std::filesystem::path &) {},
                                [](const std::filesystem::path &) {});
        const std::array<RunCheckpoint::Tracked, 2> kept{track(checkpoint, "work", work),
                                                         track(checkpoint, "peak", peak)};
        run_phase(checkpoint, "probe", steps, [&](auto done, auto total, const auto &hook) {
          context.progress.begin_phase("probe", total);
          for (unsigned long long step = done + 1; step <= total; ++step)
            {
              if (step == fail_at_step)
                throw RunFailure("probe failed at step " + std::to_string(step) + " as requested");
              if (step == remove_output_at_step)
                std::filesystem::remove_all(context.results.directory());
              const double fraction = static_cast<double>(step) / steps;
              const double force    = amplitude * (sine ? std::sin(2 * M_PI * fraction) : fraction);
              work += force * radius / steps;
              peak = std::max(peak, std::abs(force));
              history.add_row({static_cast<double>(step), fraction, force});
              context.progress.update(step, fraction);
              if (step_delay > 0)
                std::this_thread::sleep_for(std::chrono::duration<double>(step_delay));
              hook(step);
            }
          context.progress.end_phase();
          return particles::Engine::RunResult{total - done, std::nullopt};
        });
        history.close();

        context.results.set_steps(steps);
        context.results.set_particle_count(1);
        context.results.set_result("work_nN_um", work);
        context.results.set_result("peak_force_nN", peak);
        context.results.set_result("mode", sine ? "sine" : "ramp");
        context.results.add_headline("Probe work: " + format_double(work) + " nN um");
      }

    private:
      double       radius                = 0;
      unsigned int steps                 = 0;
      bool         sine                  = false;
      double       amplitude             = 0;
      unsigned int fail_at_step          = 0;
      double       step_delay            = 0;
      unsigned int remove_output_at_step = 0;
    };
  } // namespace

  CELLMECH_REGISTER_EXPERIMENT(ProbeExperiment,
                               "cli_probe",
                               "test-only probe experiment for the command-line tests")
} // namespace cellmech
