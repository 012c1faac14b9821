#include "particles/cytoskeleton/bond_harmonic.h"

#include "particles/core/instability_error.h"
#include "particles/forces/tally.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cellmech::particles::cytoskeleton
{
  BondHarmonic::BondHarmonic(std::string name, double k_bond, double max_bond_length)
      : term_name(std::move(name))
      , k(k_bond)
      , max_length(max_bond_length)
  {
    if (!(k >= 0))
      throw std::invalid_argument(term_name + ": the spring constant must be >= 0");
  }

  void
  BondHarmonic::add_bond(std::uint32_t id_a, std::uint32_t id_b, double rest_length)
  {
    if (id_a == id_b)
      throw std::invalid_argument(term_name + ": a bond needs two different particles");
    topology.add({{id_a, id_b}});
    r0.push_back(rest_length);
  }

  std::size_t
  BondHarmonic::remove_bonds_if(const std::function<bool(std::size_t)> &remove)
  {
    std::vector<char> keep(topology.size());
    for (std::size_t b = 0; b < keep.size(); ++b)
      keep[b] = !remove(b);
    std::size_t out = 0;
    for (std::size_t b = 0; b < keep.size(); ++b)
      if (keep[b])
        r0[out++] = r0[b];
    r0.resize(out);
    return topology.keep_if([&](std::size_t b) { return keep[b] != 0; });
  }

  std::size_t
  BondHarmonic::shrink_rest_lengths(double target, double step)
  {
    std::size_t above = 0;
    for (auto &r : r0)
      if (r > target)
        {
          r = std::max(target, r - step);
          above += r > target;
        }
    return above;
  }

  void
  BondHarmonic::on_reorder(const ParticleSystem &system)
  {
    topology.refresh(system);
  }

  void
  BondHarmonic::compute(const ForceContext &context, ForceBuffer &forces)
  {
    if (topology.needs_refresh())
      topology.refresh(context.system);
    // Serial: a few thousand bonds cost microseconds, and the fixed-point sums make the result
    // independent of the order anyway.
    for (std::size_t b = 0; b < topology.size(); ++b)
      {
        const auto [i, j]       = topology.indices(b);
        const Eigen::Vector3d d = separation(context, i, j);
        const double          r = d.norm();
        if (!(r <= max_length))
          {
            std::ostringstream what;
            what << term_name << ": bond " << topology.ids(b)[0] << "-" << topology.ids(b)[1]
                 << " over-stretched: length " << r << " > " << max_length;
            throw InstabilityError(what.str());
          }
        // r = 0 has no direction; the force is zero there only for r0 = 0, otherwise the bond
        // pushes along x (any direction is a valid subgradient, and the set has measure zero).
        const Eigen::Vector3d e = r > 0 ? Eigen::Vector3d(d / r) : Eigen::Vector3d::UnitX();
        const Eigen::Vector3d f = -2 * k * (r - r0[b]) * e;
        forces.add(i, f[0], f[1], f[2]);
        forces.add(j, -f[0], -f[1], -f[2]);
        tally_tuple<2>(context,
                       {{i, j}},
                       {{Eigen::Vector3d::Zero(), -d}},
                       {{f, -f}},
                       bond_energy(k, r0[b], r));
      }
  }

  void
  BondHarmonic::write_state(io::Hdf5File &file, const std::string &group) const
  {
    topology.write(file, group + "bonds");
    file.write(group + "rest_lengths", r0);
  }

  void
  BondHarmonic::read_state(const io::Hdf5File &file, const std::string &group)
  {
    topology.read(file, group + "bonds");
    r0 = file.read<double>(group + "rest_lengths");
    if (r0.size() != topology.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               " rest lengths do not match the bonds");
  }
} // namespace cellmech::particles::cytoskeleton
