#include "particles/core/units.h"

#include <deal.II/base/parameter_handler.h>

#include <limits>
#include <sstream>

namespace cellmech::particles
{
  namespace
  {
    std::string
    exact(double v)
    {
      std::ostringstream out;
      out.precision(17);
      out << v;
      return out.str();
    }
  } // namespace

  void
  Units::declare_parameters(dealii::ParameterHandler &prm)
  {
    const Units defaults;
    prm.enter_subsection("Units");
    prm.declare_entry("Length",
                      exact(defaults.length_m),
                      dealii::Patterns::Double(std::numeric_limits<double>::min()),
                      "[m] SI value of one simulation length unit (default 1 um: the paper's "
                      "spring constants and Sneddon depth window, see docs/units.md).");
    prm.declare_entry("Energy",
                      exact(defaults.energy_J),
                      dealii::Patterns::Double(std::numeric_limits<double>::min()),
                      "[J] SI value of one simulation energy unit (default 1.15e-18 J: Table 1's "
                      "k_f, k_A, k_fbend, k_f-A and k_t all map with it).");
    prm.declare_entry("Time",
                      exact(defaults.time_s),
                      dealii::Patterns::Double(std::numeric_limits<double>::min()),
                      "[s] SI value of one simulation time unit (default 3.33e-5 s: Table 1's "
                      "zero-force unbinding rate, 78 1/s = 2.6e-3 per time unit).");
    prm.leave_subsection();
  }

  void
  Units::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Units");
    length_m = prm.get_double("Length");
    energy_J = prm.get_double("Energy");
    time_s   = prm.get_double("Time");
    prm.leave_subsection();
  }
} // namespace cellmech::particles
