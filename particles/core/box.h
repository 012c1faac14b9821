#pragma once
// The simulation box: periodic in any subset of x, y, z (open otherwise), with optional
// Lees-Edwards sliding images for bulk shear: flow along x, gradient along y. The image of a
// particle one box length up in y is displaced by +offset(t) in x and moves +shear_velocity(t)
// faster in x.

#include <array>
#include <cmath>

namespace cellmech::particles
{
  enum class LeesEdwardsMode
  {
    none,
    steady,     ///< constant shear rate: offset = rate * L_y * t
    oscillatory ///< strain gamma0 sin(2 pi f t): offset = gamma0 L_y sin(2 pi f t)
  };

  class Box
  {
  public:
    Box() = default;
    Box(const std::array<double, 3> &lengths, const std::array<bool, 3> &periodic);

    void
    set_lees_edwards(LeesEdwardsMode mode,
                     double          shear_rate,
                     double          strain_amplitude,
                     double          frequency);

    const std::array<double, 3> &
    lengths() const
    {
      return length;
    }
    const std::array<bool, 3> &
    periodic() const
    {
      return is_periodic;
    }
    double
    volume() const
    {
      return length[0] * length[1] * length[2];
    }
    LeesEdwardsMode
    lees_edwards_mode() const
    {
      return le_mode;
    }

    /// Shear strain of the box at time t, and its rate.
    double
    shear_strain(double time) const;
    double
    shear_strain_rate(double time) const;

    /// x displacement and x velocity of the image one box length up in y.
    double
    image_offset(double time) const
    {
      return wrap_offset(shear_strain(time) * length[1]);
    }
    double
    image_velocity(double time) const
    {
      return shear_strain_rate(time) * length[1];
    }

    /// 1/L in periodic directions, 0 in open ones: round(d * inv) is then the image count without a
    /// branch, which lets the pair kernels use one code path for every boundary combination.
    const std::array<double, 3> &
    inverse_periodic_lengths() const
    {
      return inv_length;
    }

    /// Bring a position into the primary cell, updating its image counters and (Lees-Edwards) its x
    /// velocity. Open directions are left alone.
    void
    wrap(double &x, double &y, double &z, double &vx, int &ix, int &iy, int &iz, double time) const;

    /// Minimum-image separation a - b (and relative x velocity shift for Lees-Edwards). Inline,
    /// and open directions skipped: the bonded terms call it once per bond, and on the baseline
    /// instruction set each rounding is a libm call (6 % of a closed whole cell's step).
    void
    minimum_image(double &dx, double &dy, double &dz, double &dvx, double time) const
    {
      if (is_periodic[1])
        {
          const double ky = std::nearbyint(dy * inv_length[1]);
          dy -= ky * length[1];
          if (le_mode != LeesEdwardsMode::none)
            {
              dx -= ky * image_offset(time);
              dvx -= ky * image_velocity(time);
            }
        }
      if (is_periodic[0])
        dx -= std::nearbyint(dx * inv_length[0]) * length[0];
      if (is_periodic[2])
        dz -= std::nearbyint(dz * inv_length[2]) * length[2];
    }

  private:
    double
    wrap_offset(double offset) const
    {
      return offset - length[0] * std::floor(offset / length[0]);
    }

    std::array<double, 3> length       = {{1, 1, 1}};
    std::array<bool, 3>   is_periodic  = {{false, false, false}};
    std::array<double, 3> inv_length   = {{0, 0, 0}};
    LeesEdwardsMode       le_mode      = LeesEdwardsMode::none;
    double                le_rate      = 0;
    double                le_amplitude = 0;
    double                le_frequency = 0;
  };
} // namespace cellmech::particles
