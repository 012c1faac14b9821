#include "particles/core/units.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

using namespace cellmech::particles;

TEST(Units, DefaultMappingReproducesTableOneSpringConstants)
{
  const Units u;
  // k_f = 8e4 energy/length^2 is 0.092 N/m; k_fbend = 350 energy is 4.025e-16 J.
  EXPECT_NEAR(u.tension_N_per_m(8e4), 0.092, 1e-6);
  EXPECT_NEAR(u.energy_joule(350), 4.025e-16, 1e-19);
  // k0 = 2.6e-3 per time unit is 78 1/s.
  EXPECT_NEAR(u.frequency_Hz(2.6e-3), 78.0, 1e-9);
}

TEST(Units, RoundTripsAndSceneValues)
{
  dealii::ParameterHandler prm;
  Units::declare_parameters(prm);
  prm.parse_input_from_string("subsection Units\n set Length = 2e-6\n set Energy = 4e-21\n"
                              " set Time = 1e-3\nend\n");
  Units u;
  u.parse_parameters(prm);
  EXPECT_DOUBLE_EQ(u.length_um(1.0), 2.0);
  EXPECT_NEAR(u.from_pressure_Pa(u.pressure_Pa(3.0)), 3.0, 1e-12);
  EXPECT_NEAR(u.from_velocity_um_per_s(u.velocity_m_per_s(0.5) * 1e6), 0.5, 1e-12);
  EXPECT_NEAR(u.pressure_Pa(1.0), 4e-21 / 8e-18, 1e-15);
  EXPECT_THROW(prm.parse_input_from_string("subsection Units\n set Length = 0\nend\n"),
               std::exception);
}
