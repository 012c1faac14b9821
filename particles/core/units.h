#pragma once
// Simulation units and their SI values. Three base units (length, energy, time) are chosen in the
// scene's `Units` block; every derived unit (force, pressure, frequency, viscosity, mass) follows
// from them, and every SI number a case writes passes through this object. The default mapping and
// the reasons for it are in docs/units.md; it is fixed in advance, never fitted to a result.

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class Units
  {
  public:
    /// Base units in SI: metres, joules and seconds per simulation unit.
    double length_m = 1.0e-6;
    double energy_J = 1.15e-18;
    double time_s   = 3.3333333333333335e-5;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);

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
    /// Two-dimensional (membrane) moduli and tensions: energy per area.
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
