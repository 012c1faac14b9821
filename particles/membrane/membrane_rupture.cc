#include "particles/membrane/membrane_rupture.h"

#include <algorithm>
#include <cmath>
#include <deal.II/base/parameter_handler.h>
#include <sstream>
#include <stdexcept>

namespace cellmech::particles
{
  void
  MembraneRupture::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("Rupture threshold",
                      "2",
                      dealii::Patterns::Double(1.0),
                      "[l0] A membrane bond longer than this many rest lengths breaks (paper: 2).");
  }

  void
  MembraneRupture::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    threshold = prm.get_double("Rupture threshold");
  }

  MembraneRupture::MembraneRupture(MembraneWlcPow       &wlc_term,
                                   MembraneViscousBonds *viscous_term,
                                   const Parameters     &parameters)
      : wlc(wlc_term)
      , viscous(viscous_term)
      , prm(parameters)
  {
    if (!(prm.threshold > 1))
      throw std::invalid_argument("membrane rupture: the threshold must exceed 1 (x l0)");
  }

  Eigen::Vector3d
  MembraneRupture::bond_vector(const ParticleSystem &s,
                               const Box            &box,
                               double                time,
                               std::size_t           k) const
  {
    const auto i = s.index(wlc.bonds().ids(k)[0]), j = s.index(wlc.bonds().ids(k)[1]);
    double     dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j], dv = 0;
    box.minimum_image(dx, dy, dz, dv, time);
    return {dx, dy, dz};
  }

  void
  MembraneRupture::end_of_step(PluginContext &context)
  {
    const ParticleSystem &s     = context.system;
    const auto           &bonds = wlc.bonds();
    std::vector<char>     breaks(bonds.size(), 0);
    std::size_t           n_new = 0;
    for (std::size_t k = 0; k < bonds.size(); ++k)
      {
        const Eigen::Vector3d d = bond_vector(s, context.box, context.time, k);
        const double          l = d.norm();
        if (l > prm.threshold * wlc.constants(k).l0)
          {
            breaks[k] = 1;
            ++n_new;
            Event e;
            e.time       = context.time;
            e.step       = context.step;
            e.id_a       = bonds.ids(k)[0];
            e.id_b       = bonds.ids(k)[1];
            const auto j = s.index(bonds.ids(k)[1]);
            e.position   = Eigen::Vector3d(s.x[j], s.y[j], s.z[j]) + 0.5 * d;
            e.length     = l;
            broken.push_back(e);
          }
      }
    if (n_new == 0)
      return;
    for (std::size_t e = broken.size() - n_new; e < broken.size(); ++e)
      if (viscous)
        viscous->remove_bond(broken[e].id_a, broken[e].id_b);
    wlc.remove_bonds([&](std::size_t k) { return breaks[k] != 0; });
  }

  double
  MembraneRupture::max_stretch(const ParticleSystem &s, const Box &box, double time) const
  {
    double largest = 0;
    for (std::size_t k = 0; k < wlc.bonds().size(); ++k)
      largest = std::max(largest, bond_vector(s, box, time, k).norm() / wlc.constants(k).l0);
    return largest;
  }

  std::string
  MembraneRupture::describe_first() const
  {
    if (broken.empty())
      return {};
    const Event       &e = broken.front();
    std::ostringstream out;
    out << "bond " << e.id_a << "-" << e.id_b << " (length " << e.length << " > " << prm.threshold
        << " l0) at (" << e.position[0] << ", " << e.position[1] << ", " << e.position[2]
        << "), step " << e.step << ", t = " << e.time;
    if (broken.size() > 1)
      out << "; " << broken.size() << " bonds broken in all";
    return out.str();
  }

  void
  MembraneRupture::write_state(io::Hdf5File &file, const std::string &group) const
  {
    std::vector<double> rows;
    for (const auto &e : broken)
      rows.insert(rows.end(),
                  {e.time,
                   static_cast<double>(e.step),
                   static_cast<double>(e.id_a),
                   static_cast<double>(e.id_b),
                   e.position[0],
                   e.position[1],
                   e.position[2],
                   e.length});
    file.write_matrix(group + "events", rows, 8);
  }

  void
  MembraneRupture::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const auto rows = file.read<double>(group + "events");
    broken.clear();
    for (std::size_t k = 0; k + 8 <= rows.size(); k += 8)
      {
        Event e;
        e.time     = rows[k];
        e.step     = static_cast<std::uint64_t>(rows[k + 1]);
        e.id_a     = static_cast<std::uint32_t>(rows[k + 2]);
        e.id_b     = static_cast<std::uint32_t>(rows[k + 3]);
        e.position = Eigen::Vector3d(rows[k + 4], rows[k + 5], rows[k + 6]);
        e.length   = rows[k + 7];
        broken.push_back(e);
      }
  }
} // namespace cellmech::particles
