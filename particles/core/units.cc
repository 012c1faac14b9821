#include "particles/core/units.h"

#include "particles/core/parameter_error.h"

#include <deal.II/base/parameter_handler.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cellmech::particles
{
  namespace
  {
    /// The shortest form that reads back to the same double ("1e-06", not
    /// "9.9999999999999995e-07").
    std::string
    exact(double v)
    {
      char       buffer[64];
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
      return std::string(buffer, result.ptr);
    }

    std::string
    short_form(double v)
    {
      std::ostringstream out;
      out.precision(4);
      out << v;
      return out.str();
    }

    /// Time per unit in every named mapping: k0 = 2.6e-3 per time unit is 78 1/s (the only rate
    /// in Table 1).
    double
    table1_time_unit()
    {
      return table1::k0_sim / table1::k0_per_s;
    }

    /// Spring constant (energy per area) per unit: k_f = 8e4 is 0.092 N/m (k_A gives the same).
    double
    table1_spring_unit()
    {
      return table1::k_f_N_per_m / table1::k_f_sim;
    }

    struct BaseEntry
    {
      const char *name;
      const char *unit;
      double Units::*value;
      const char    *what;
    };

    const BaseEntry base_entries[] = {{"Length", "m", &Units::length_m, "length"},
                                      {"Energy", "J", &Units::energy_J, "energy"},
                                      {"Time", "s", &Units::time_s, "time"}};


    /// A named mapping: the energy per unit from one row of Table 1, the length from the springs
    /// (energy / length^2 = the spring unit), the time from k0.
    Units
    table1_mapping(const Units::Mapping mapping, const double energy_J)
    {
      Units u;
      u.mapping  = mapping;
      u.energy_J = energy_J;
      u.length_m = std::sqrt(energy_J / table1_spring_unit());
      u.time_s   = table1_time_unit();
      return u;
    }
  } // namespace


  Units
  Units::mechanical()
  {
    return table1_mapping(Mapping::mechanical, table1::k_fbend_J / table1::k_fbend_sim);
  }


  Units
  Units::thermal()
  {
    return table1_mapping(Mapping::thermal, table1::kBT_J / table1::kBT_sim);
  }


  Units
  Units::custom(const double length, const double energy, const double time)
  {
    for (const double v : {length, energy, time})
      if (!(v > 0) || !std::isfinite(v))
        throw std::invalid_argument("Units::custom: the base units must be positive and finite");
    Units u;
    u.mapping  = Mapping::custom;
    u.length_m = length;
    u.energy_J = energy;
    u.time_s   = time;
    return u;
  }


  Units
  Units::of(const Mapping m)
  {
    switch (m)
      {
        case Mapping::mechanical:
          return mechanical();
        case Mapping::thermal:
          return thermal();
        case Mapping::custom:
          break;
      }
    throw std::invalid_argument("Units::of: the custom mapping derives nothing");
  }


  std::string
  Units::name(const Mapping m)
  {
    switch (m)
      {
        case Mapping::mechanical:
          return "mechanical";
        case Mapping::thermal:
          return "thermal";
        case Mapping::custom:
          return "custom";
      }
    return "unknown";
  }


  void
  Units::declare_parameters(dealii::ParameterHandler &prm)
  {
    const Units mech = mechanical(), therm = thermal();
    prm.enter_subsection("Units");
    prm.declare_entry(
        "Mapping",
        "mechanical",
        dealii::Patterns::Selection("mechanical|thermal|custom"),
        "Which SI values one simulation unit of length, energy and time stands for (LAMMPS's "
        "`units` styles; docs/units.md). mechanical: Table 1's spring constants and bending "
        "stiffnesses (" +
            short_form(mech.length_m) + " m, " + short_form(mech.energy_J) + " J, " +
            short_form(mech.time_s) +
            " s); thermal: Table 1's energy scale kBT and spring "
            "constants (" +
            short_form(therm.length_m) + " m, " + short_form(therm.energy_J) + " J, " +
            short_form(therm.time_s) +
            " s); custom: Length, Energy and Time as set below. The "
            "mapping only relabels the output: the run and every *_sim result are the same under "
            "any mapping, except where a scene value is itself in SI units (e.g. microinjection's "
            "Suction/Pressure in kPa).");
    const char *derivation[] = {"mechanical sqrt(k_fbend / k_f), thermal sqrt(kBT / k_f)",
                                "mechanical k_fbend, thermal kBT",
                                "both from k0 = 78 1/s"};
    for (std::size_t k = 0; k < 3; ++k)
      {
        const BaseEntry &e = base_entries[k];
        prm.declare_entry(e.name,
                          exact(mech.*e.value),
                          dealii::Patterns::Double(0.0),
                          std::string("[") + e.unit + "] SI value of one simulation " + e.what +
                              " unit. Read with Mapping = custom (must be > 0); the other "
                              "mappings derive it (" +
                              derivation[k] + ": " + short_form(mech.*e.value) + " and " +
                              short_form(therm.*e.value) + " " + e.unit +
                              "), and the derived value is what a listing of the scene and "
                              "summary.json show.");
      }
    prm.leave_subsection();
  }


  void
  Units::parse_parameters(dealii::ParameterHandler                       &prm,
                          const std::function<bool(const std::string &)> &is_set)
  {
    prm.enter_subsection("Units");
    const std::string chosen = prm.get("Mapping");
    double            values[3];
    for (std::size_t k = 0; k < 3; ++k)
      values[k] = prm.get_double(base_entries[k].name);
    prm.leave_subsection();

    const Mapping m = chosen == "thermal"  ? Mapping::thermal
                      : chosen == "custom" ? Mapping::custom
                                           : Mapping::mechanical;
    if (m == Mapping::custom)
      {
        for (std::size_t k = 0; k < 3; ++k)
          if (!(values[k] > 0) || !std::isfinite(values[k]))
            throw ParameterError(std::string("Units/") + base_entries[k].name,
                                 "must be positive and finite with Mapping = custom, got " +
                                     exact(values[k]) + " " + base_entries[k].unit);
        *this = custom(values[0], values[1], values[2]);
        return;
      }

    // A named mapping derives all three; a value the scene sets to anything else would be
    // silently overridden, so it is refused.
    const Units derived = of(m), defaults = mechanical();
    for (std::size_t k = 0; k < 3; ++k)
      {
        const BaseEntry &e   = base_entries[k];
        const bool       set = is_set ? is_set(e.name) : values[k] != defaults.*e.value;
        if (set && values[k] != derived.*e.value)
          throw ParameterError(std::string("Units/") + e.name,
                               exact(values[k]) + " " + e.unit + " is not what Mapping = " +
                                   chosen + " derives (" + exact(derived.*e.value) + " " + e.unit +
                                   "); the three base units are read only with "
                                   "Mapping = custom");
      }
    *this = derived;
  }


  void
  Units::write_parameters(dealii::ParameterHandler &prm) const
  {
    prm.enter_subsection("Units");
    prm.set("Mapping", mapping_name());
    for (const BaseEntry &e : base_entries)
      prm.set(e.name, exact(this->*e.value));
    prm.leave_subsection();
  }


  double
  Units::si_per_unit(const std::string &u) const
  {
    const double L = length_m, E = energy_J, T = time_s;
    if (u == "m")
      return L;
    if (u == "um")
      return L * 1e6;
    if (u == "nm")
      return L * 1e9;
    if (u == "um2")
      return (L * 1e6) * (L * 1e6);
    if (u == "s")
      return T;
    if (u == "Hz")
      return 1 / T;
    if (u == "J")
      return E;
    if (u == "N")
      return E / L;
    if (u == "nN")
      return E / L * 1e9;
    if (u == "pN")
      return E / L * 1e12;
    if (u == "Pa")
      return E / (L * L * L);
    if (u == "kPa")
      return E / (L * L * L) * 1e-3;
    if (u == "N_per_m")
      return E / (L * L);
    if (u == "um_per_s")
      return L / T * 1e6;
    if (u == "Pa_s")
      return E / (L * L * L) * T;
    if (u == "nN_um")
      return E * 1e15;
    throw std::invalid_argument("Units::si_per_unit: unknown unit '" + u + "'");
  }
} // namespace cellmech::particles
