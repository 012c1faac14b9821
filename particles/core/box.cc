#include "particles/core/box.h"

#include <stdexcept>

namespace cellmech::particles
{
  Box::Box(const std::array<double, 3> &lengths, const std::array<bool, 3> &periodic)
      : length(lengths)
      , is_periodic(periodic)
  {
    for (unsigned int d = 0; d < 3; ++d)
      {
        if (!(length[d] > 0))
          throw std::invalid_argument("box lengths must be positive");
        inv_length[d] = is_periodic[d] ? 1.0 / length[d] : 0.0;
      }
  }

  void
  Box::set_lees_edwards(LeesEdwardsMode mode,
                        double          shear_rate,
                        double          strain_amplitude,
                        double          frequency)
  {
    if (mode != LeesEdwardsMode::none && !(is_periodic[0] && is_periodic[1]))
      throw std::invalid_argument("Lees-Edwards images need a box periodic in x and y");
    le_mode      = mode;
    le_rate      = shear_rate;
    le_amplitude = strain_amplitude;
    le_frequency = frequency;
  }

  double
  Box::shear_strain(double time) const
  {
    switch (le_mode)
      {
        case LeesEdwardsMode::steady:
          return le_rate * time;
        case LeesEdwardsMode::oscillatory:
          return le_amplitude * std::sin(2 * M_PI * le_frequency * time);
        case LeesEdwardsMode::none:
          break;
      }
    return 0;
  }

  double
  Box::shear_strain_rate(double time) const
  {
    switch (le_mode)
      {
        case LeesEdwardsMode::steady:
          return le_rate;
        case LeesEdwardsMode::oscillatory:
          return le_amplitude * 2 * M_PI * le_frequency * std::cos(2 * M_PI * le_frequency * time);
        case LeesEdwardsMode::none:
          break;
      }
    return 0;
  }

  void
  Box::wrap(double &x, double &y, double &z, double &vx, int &ix, int &iy, int &iz, double time)
      const
  {
    if (is_periodic[1])
      {
        const double k = std::floor(y * inv_length[1]);
        if (k != 0)
          {
            y -= k * length[1];
            iy += static_cast<int>(k);
            if (le_mode != LeesEdwardsMode::none)
              {
                // Leaving through the top means re-entering from below, where the images lag
                // behind.
                x -= k * image_offset(time);
                vx -= k * image_velocity(time);
              }
          }
      }
    if (is_periodic[0])
      {
        const double k = std::floor(x * inv_length[0]);
        x -= k * length[0];
        ix += static_cast<int>(k);
      }
    if (is_periodic[2])
      {
        const double k = std::floor(z * inv_length[2]);
        z -= k * length[2];
        iz += static_cast<int>(k);
      }
  }
} // namespace cellmech::particles
