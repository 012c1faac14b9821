#pragma once
// The body of the `cellmech` program. Both the real executable (cases/main.cc, linked with every
// case) and the test driver (linked with a probe experiment only) call run_main(), so that the
// command line, scene reading, result files and exit codes are tested without any physics.

#include <functional>
#include <iosfwd>

namespace cellmech
{
  /// Exit codes: 0 success, 1 internal error (a bug), 2 bad input (InputError), 3 the run itself
  /// failed (RunFailure).
  int
  run_main(int argc, char **argv);

  /// deal.II writes nothing of its own: no deallog on the console, and its exceptions carry no
  /// stack trace (report_errors() turns their messages into one line). run_main() calls it first.
  void
  quiet_dealii();

  /// The program's error policy around `body`: its return value, or for an exception one line on
  /// `err` ("cellmech: error: ..." for InputError, "cellmech: run failed: ..." for RunFailure,
  /// "cellmech: internal error: ..." for anything else) and the exit code above.
  int
  report_errors(const std::function<int()> &body, std::ostream &err);
} // namespace cellmech
