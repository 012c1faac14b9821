#include "particles/forces/force_term.h"

namespace cellmech::particles
{
  VirialTally &
  VirialTally::operator+=(const VirialTally &o)
  {
    energy += o.energy;
    for (unsigned int c = 0; c < 6; ++c)
      {
        conservative[c] += o.conservative[c];
        dissipative[c] += o.dissipative[c];
        random[c] += o.random[c];
      }
    return *this;
  }

  void
  KernelState::resize(std::size_t n)
  {
    positions.resize(record * n);
    velocities.resize(record * n);
  }
} // namespace cellmech::particles
