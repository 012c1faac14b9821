#pragma once
// The error the continuum throws when a solve fails during a run: a linear solver that does not
// converge, an IDA step that fails, an equilibrium Newton iteration that does not converge, an
// inverted element. The message says what failed and at which time; the program reports it as a
// failed run (exit 3), not as a bug. No deal.II here, so that cases can catch it.

#include <sstream>
#include <stdexcept>
#include <string>

namespace cellmech::continuum
{
  class SolveFailure : public std::runtime_error
  {
  public:
    explicit SolveFailure(const std::string &what)
        : std::runtime_error(what)
    {
    }

    /// A number for a message in its shortest ostream form ("0.0336", "1e-12", "2").
    static std::string
    number(const double value)
    {
      std::ostringstream text;
      text << value;
      return text.str();
    }
  };
} // namespace cellmech::continuum
