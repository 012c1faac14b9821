// The unit mappings (particles/core/units.h, docs/units.md): each named mapping against the rows of
// Table 1 it is derived from, the rows it contradicts, custom values, and the `Units` block.

#include "particles/core/parameter_error.h"
#include "particles/core/units.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace cellmech::particles;

namespace
{
  /// Relative difference.
  double
  rel(double a, double b)
  {
    return std::abs(a - b) / std::abs(b);
  }

  Units
  parsed(const std::string &block)
  {
    dealii::ParameterHandler prm;
    Units::declare_parameters(prm);
    prm.parse_input_from_string("subsection Units\n" + block + "end\n");
    Units u;
    u.parse_parameters(prm);
    return u;
  }
} // namespace

TEST(Units, DefaultIsTheMechanicalMapping)
{
  const Units u, m = Units::mechanical();
  EXPECT_EQ(u.mapping, Units::Mapping::mechanical);
  EXPECT_EQ(m.mapping_name(), "mechanical");
  // Derived from Table 1 in code, the literal defaults to the last bit.
  EXPECT_EQ(m.length_m, u.length_m);
  EXPECT_EQ(m.energy_J, u.energy_J);
  EXPECT_EQ(m.time_s, u.time_s);
  EXPECT_EQ(m.length_m, 1e-6);
  EXPECT_EQ(m.energy_J, 1.15e-18);
}

TEST(Units, MechanicalMappingReproducesItsTableOneRows)
{
  const Units u = Units::mechanical();
  // Used: k_f, k_A (springs), k_fbend, k_f-A (bending), k0 (time), sigma_off (1 um per unit).
  EXPECT_LT(rel(u.tension_N_per_m(table1::k_f_sim), table1::k_f_N_per_m), 1e-12);
  EXPECT_LT(rel(u.tension_N_per_m(table1::k_A_sim), table1::k_A_N_per_m), 1e-12);
  EXPECT_LT(rel(u.energy_joule(table1::k_fbend_sim), table1::k_fbend_J), 1e-12);
  EXPECT_LT(rel(u.energy_joule(table1::k_fA_sim), table1::k_fA_J), 1e-12);
  EXPECT_LT(rel(u.frequency_Hz(table1::k0_sim), table1::k0_per_s), 1e-12);
  EXPECT_LT(rel(u.length_um(table1::sigma_off_sim) * 1e-6, table1::sigma_off_m), 1e-12);
  EXPECT_LT(rel(u.pressure_Pa(1.0), 1.15), 1e-12);
  EXPECT_LT(rel(u.force_nN(1.0), 1.15e-3), 1e-12);
}

TEST(Units, MechanicalMappingContradictsKbtRadiusAndTorsion)
{
  const Units u = Units::mechanical();
  // kBT = 1 maps to 1.15e-18 J, 279 times Table 1's 4.1164e-21 J.
  EXPECT_NEAR(u.energy_joule(table1::kBT_sim) / table1::kBT_J, 279.37, 0.01);
  // r_c = 8 maps to 8 um, not 120 um.
  EXPECT_NEAR(u.length_um(table1::r_c_sim) * 1e-6 / table1::r_c_m, 1.0 / 15.0, 1e-12);
  // k_t: 4.7e-16 J / 470 = 1.00e-18 J per unit, not 1.15e-18: 470 maps to 5.405e-16 J.
  EXPECT_LT(rel(table1::k_t_J / table1::k_t_sim, 1.0e-18), 1e-12);
  EXPECT_LT(rel(u.energy_joule(table1::k_t_sim), 5.405e-16), 1e-12);
}

TEST(Units, ThermalMappingFromKbtAndTheSpringConstants)
{
  const Units u = Units::thermal();
  EXPECT_EQ(u.mapping_name(), "thermal");
  // Used: kBT (energy), k_f and k_A (springs: length = sqrt(kBT / 1.15e-6 N/m)), k0 (time).
  EXPECT_EQ(u.energy_J, table1::kBT_J);
  EXPECT_LT(rel(u.length_m, std::sqrt(4.1164e-21 / 1.15e-6)), 1e-15);
  EXPECT_NEAR(u.length_m * 1e9, 59.8287, 1e-4); // about 60 nm
  EXPECT_LT(rel(u.tension_N_per_m(table1::k_f_sim), table1::k_f_N_per_m), 1e-12);
  EXPECT_LT(rel(u.tension_N_per_m(table1::k_A_sim), table1::k_A_N_per_m), 1e-12);
  EXPECT_LT(rel(u.frequency_Hz(table1::k0_sim), table1::k0_per_s), 1e-12);
  EXPECT_EQ(u.time_s, Units::mechanical().time_s);
  // Derived: force 0.0688 pN, pressure 19.22 Pa, 16.71 times the mechanical pressure unit.
  EXPECT_NEAR(u.force_N(1.0) * 1e12, 0.068803, 1e-6);
  EXPECT_NEAR(u.pressure_Pa(1.0), 19.2215, 1e-4);
  EXPECT_NEAR(u.pressure_Pa(1.0) / Units::mechanical().pressure_Pa(1.0), 16.7144, 1e-4);
}

TEST(Units, ThermalMappingContradictsTheBendingRowsRadiusAndSwitch)
{
  const Units u = Units::thermal();
  // k_fbend = 350 maps to 1.44e-18 J, not 4.025e-16 J (279x); likewise k_f-A and k_t.
  EXPECT_NEAR(table1::k_fbend_J / u.energy_joule(table1::k_fbend_sim), 279.37, 0.01);
  EXPECT_NEAR(table1::k_fA_J / u.energy_joule(table1::k_fA_sim), 279.37, 0.01);
  EXPECT_NEAR(table1::k_t_J / u.energy_joule(table1::k_t_sim), 242.93, 0.01);
  // r_c = 8 is 0.479 um, not 120 um; sigma_off = 3.5e-4 is 2.09e-11 m, not 3.5e-10 m.
  EXPECT_NEAR(u.length_um(table1::r_c_sim), 0.4786, 1e-4);
  EXPECT_NEAR(u.length_um(table1::sigma_off_sim) * 1e-6 / table1::sigma_off_m, 0.05983, 1e-5);
}

TEST(Units, SiPerUnitAgreesWithTheNamedConversions)
{
  for (const Units &u : {Units::mechanical(), Units::thermal(), Units::custom(2e-6, 3e-20, 1e-3)})
    {
      EXPECT_DOUBLE_EQ(u.si_per_unit("um"), u.length_um(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("m"), u.length_m);
      EXPECT_DOUBLE_EQ(u.si_per_unit("nm"), u.length_m * 1e9);
      EXPECT_DOUBLE_EQ(u.si_per_unit("um2"), u.length_um(1) * u.length_um(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("s"), u.time_seconds(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("Hz"), u.frequency_Hz(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("J"), u.energy_joule(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("N"), u.force_N(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("nN"), u.force_nN(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("pN"), u.force_N(1) * 1e12);
      EXPECT_DOUBLE_EQ(u.si_per_unit("Pa"), u.pressure_Pa(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("kPa"), u.pressure_kPa(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("N_per_m"), u.tension_N_per_m(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("um_per_s"), u.velocity_m_per_s(1) * 1e6);
      EXPECT_DOUBLE_EQ(u.si_per_unit("Pa_s"), u.viscosity_Pa_s(1));
      EXPECT_DOUBLE_EQ(u.si_per_unit("nN_um"), u.force_nN(1) * u.length_um(1));
    }
  EXPECT_THROW(Units().si_per_unit("furlong"), std::invalid_argument);
}

TEST(Units, RoundTripsAndCustomSceneValues)
{
  const Units u = parsed(" set Mapping = custom\n set Length = 2e-6\n set Energy = 4e-21\n"
                         " set Time = 1e-3\n");
  EXPECT_EQ(u.mapping, Units::Mapping::custom);
  EXPECT_DOUBLE_EQ(u.length_um(1.0), 2.0);
  EXPECT_NEAR(u.from_pressure_Pa(u.pressure_Pa(3.0)), 3.0, 1e-12);
  EXPECT_NEAR(u.from_velocity_um_per_s(u.velocity_m_per_s(0.5) * 1e6), 0.5, 1e-12);
  EXPECT_NEAR(u.pressure_Pa(1.0), 4e-21 / 8e-18, 1e-15);
  EXPECT_DOUBLE_EQ(u.frequency_Hz(1.0), 1e3);
  // custom without values: the declared defaults, the mechanical values.
  const Units d = parsed(" set Mapping = custom\n");
  EXPECT_EQ(d.length_m, 1e-6);
  EXPECT_EQ(d.energy_J, 1.15e-18);
  // A negative value does not match the pattern.
  dealii::ParameterHandler prm;
  Units::declare_parameters(prm);
  EXPECT_THROW(prm.parse_input_from_string("subsection Units\n set Length = -1\nend\n"),
               std::exception);
  EXPECT_THROW(Units::custom(1e-6, 0, 1), std::invalid_argument);
}

TEST(Units, NamedMappingsDeriveTheBaseUnitsFromTheScene)
{
  const Units t = parsed(" set Mapping = thermal\n");
  EXPECT_EQ(t.mapping, Units::Mapping::thermal);
  EXPECT_EQ(t.length_m, Units::thermal().length_m);
  EXPECT_EQ(t.energy_J, Units::thermal().energy_J);
  EXPECT_EQ(t.time_s, Units::thermal().time_s);
  EXPECT_EQ(parsed("").mapping, Units::Mapping::mechanical);

  // The derived values written back are accepted again (what summary.json's scene holds).
  dealii::ParameterHandler prm;
  Units::declare_parameters(prm);
  Units::thermal().write_parameters(prm);
  Units again;
  again.parse_parameters(prm);
  EXPECT_EQ(again.mapping, Units::Mapping::thermal);
  EXPECT_EQ(again.length_m, Units::thermal().length_m);
  prm.enter_subsection("Units");
  EXPECT_EQ(prm.get("Mapping"), "thermal");
  EXPECT_EQ(prm.get_double("Length"), Units::thermal().length_m);
  prm.leave_subsection();
}

TEST(Units, RefusesValuesTheMappingDoesNotAllow)
{
  const auto reason = [](const std::string &block) -> std::string {
    try
      {
        parsed(block);
      }
    catch (const ParameterError &e)
      {
        return e.path() + ": " + e.reason();
      }
    return "accepted";
  };
  EXPECT_EQ(reason(" set Mapping = custom\n set Length = 0\n"),
            "Units/Length: must be positive and finite with Mapping = custom, got 0 m");
  EXPECT_EQ(reason(" set Mapping = custom\n set Time = 0\n"),
            "Units/Time: must be positive and finite with Mapping = custom, got 0 s");
  EXPECT_EQ(reason(" set Mapping = thermal\n set Energy = 2e-21\n"),
            "Units/Energy: 2e-21 J is not what Mapping = thermal derives (4.1164e-21 J); the "
            "three base units are read only with Mapping = custom");
  EXPECT_EQ(reason(" set Length = 2e-6\n"),
            "Units/Length: 2e-06 m is not what Mapping = mechanical derives (1e-06 m); the "
            "three base units are read only with Mapping = custom");
  // A bad mapping name does not match the selection.
  dealii::ParameterHandler prm;
  Units::declare_parameters(prm);
  EXPECT_THROW(prm.parse_input_from_string("subsection Units\n set Mapping = lj\nend\n"),
               std::exception);
}
