#pragma once
// The error a force term, the integrator or a plugin throws when the run has become unstable (NaN,
// a particle jumping more than allowed in one step, an over-stretched bond). The engine adds the
// step and time, saves the last good state and stops the run; the message says what and where.

#include <stdexcept>
#include <string>

namespace cellmech::particles
{
  class InstabilityError : public std::runtime_error
  {
  public:
    explicit InstabilityError(const std::string &what)
        : std::runtime_error(what)
    {
    }
  };
} // namespace cellmech::particles
