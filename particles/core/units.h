#pragma once
// Simulation units and their SI values. Three base units (length, energy, time) follow from the
// scene's `Units` block: a named mapping (LAMMPS's `units` styles are the model) derived from rows
// of the paper's Table 1, or three custom values. Every derived unit (force, pressure, frequency,
// viscosity) follows from them, and every SI number a case writes passes through this object. The
// mappings, the rows each one uses and the rows it contradicts are in docs/units.md; none is
// fitted to a result.

#include <functional>
#include <string>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  /// The rows of the paper's Table 1 that pair a simulation value with a physical one (SI).
  namespace table1
  {
    inline constexpr double kBT_J = 4.1164e-21, kBT_sim = 1;               ///< energy scale
    inline constexpr double k_f_N_per_m = 0.092, k_f_sim = 8e4;            ///< filament spring
    inline constexpr double k_A_N_per_m = 0.0092, k_A_sim = 8e3;           ///< ACP spring
    inline constexpr double k_fbend_J = 4.025e-16, k_fbend_sim = 350;      ///< filament bending
    inline constexpr double k_fA_J = 6.325e-16, k_fA_sim = 550;            ///< ACP-filament bending
    inline constexpr double k_t_J = 4.7e-16, k_t_sim = 470;                ///< ACP-filament torsion
    inline constexpr double k0_per_s = 78, k0_sim = 26e-4;                 ///< zero-force unbinding
    inline constexpr double r_c_m = 120e-6, r_c_sim = 8;                   ///< cell radius
    inline constexpr double sigma_off_m = 3.5e-10, sigma_off_sim = 3.5e-4; ///< switch strength
  }                                                                        // namespace table1

  class Units
  {
  public:
    enum class Mapping
    {
      /// Table 1's spring constants and bending stiffnesses: 1 um, 1.15e-18 J (the default).
      mechanical,
      /// Table 1's energy scale and spring constants: kBT = 4.1164e-21 J, sqrt(kBT / k) = 59.8 nm.
      thermal,
      /// Length, Energy and Time as the scene gives them.
      custom
    };

    Mapping mapping = Mapping::mechanical;
    /// Base units in SI: metres, joules and seconds per simulation unit (the mechanical mapping
    /// until parse_parameters() or a factory says otherwise).
    double length_m = 1.0e-6;
    double energy_J = 1.15e-18;
    double time_s   = 3.3333333333333335e-5;

    /// Energy per unit from k_fbend (k_f-A gives the same), the spring unit from k_f (k_A gives
    /// the same), length = sqrt(energy / spring), time from k0.
    static Units
    mechanical();
    /// Energy per unit = kBT, the spring unit from k_f, length = sqrt(kBT / spring), time from k0.
    static Units
    thermal();
    /// Throws std::invalid_argument unless all three are positive and finite.
    static Units
    custom(double length_m, double energy_J, double time_s);
    /// The units a named mapping derives (mechanical or thermal).
    static Units
    of(Mapping mapping);

    static std::string
    name(Mapping mapping);
    std::string
    mapping_name() const
    {
      return name(mapping);
    }

    /// `Units`: Mapping, and Length, Energy and Time (read with Mapping = custom; the other
    /// mappings derive them, and a scene that sets one of them to another value is refused).
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError ("Units/Length", reason) for a value the mapping does not allow:
    /// with custom, one that is not positive; with a named mapping, one the scene sets to
    /// another value than the mapping derives. `is_set(name)` says whether the scene sets the
    /// entry `name` ("Length"); without it, a value other than the declared default counts as
    /// set.
    void
    parse_parameters(dealii::ParameterHandler                       &prm,
                     const std::function<bool(const std::string &)> &is_set = {});
    /// Write the three base values into `Units` (what a named mapping derives), so that a
    /// listing of the parameters or summary.json's scene shows the values in use.
    void
    write_parameters(dealii::ParameterHandler &prm) const;

    /// The SI value of one simulation unit of the quantity that `si_unit` measures, in that unit:
    /// "m", "um", "nm", "um2", "s", "Hz", "J", "N", "nN", "pN", "Pa", "kPa", "N_per_m",
    /// "um_per_s", "Pa_s", "nN_um". A result x (simulation units) is x * si_per_unit(u) in u.
    /// Throws std::invalid_argument for any other name.
    double
    si_per_unit(const std::string &si_unit) const;

    double
    length_um(double l) const
    {
      return l * length_m * 1e6;
    }
    double
    time_seconds(double t) const
    {
      return t * time_s;
    }
    double
    frequency_Hz(double f) const
    {
      return f / time_s;
    }
    double
    energy_joule(double e) const
    {
      return e * energy_J;
    }
    double
    force_N(double f) const
    {
      return f * energy_J / length_m;
    }
    double
    force_nN(double f) const
    {
      return force_N(f) * 1e9;
    }
    /// Pressure, stress and three-dimensional moduli.
    double
    pressure_Pa(double p) const
    {
      return p * energy_J / (length_m * length_m * length_m);
    }
    double
    pressure_kPa(double p) const
    {
      return pressure_Pa(p) * 1e-3;
    }
    /// Two-dimensional (membrane) moduli, tensions and spring constants: energy per area.
    double
    tension_N_per_m(double t) const
    {
      return t * energy_J / (length_m * length_m);
    }
    /// Dynamic viscosity (pressure x time).
    double
    viscosity_Pa_s(double eta) const
    {
      return pressure_Pa(eta) * time_s;
    }
    double
    velocity_m_per_s(double v) const
    {
      return v * length_m / time_s;
    }

    /// Simulation values of SI inputs (pressures in a scene, pipette speeds).
    double
    from_pressure_Pa(double p) const
    {
      return p / pressure_Pa(1.0);
    }
    double
    from_velocity_um_per_s(double v) const
    {
      return v * 1e-6 / velocity_m_per_s(1.0);
    }
    double
    from_length_um(double l) const
    {
      return l / length_um(1.0);
    }
    double
    from_time_s(double t) const
    {
      return t / time_s;
    }
  };
} // namespace cellmech::particles
