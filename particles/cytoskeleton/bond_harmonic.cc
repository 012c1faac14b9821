#include "particles/cytoskeleton/bond_harmonic.h"

#include "particles/core/instability_error.h"
#include "particles/forces/tally.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
    if (weight_field)
      {
        // Without positions here: weighed at the next compute().
        bond_weights.resize(bond_weights.size() + stride(),
                            std::numeric_limits<double>::quiet_NaN());
        pending_weights = true;
      }
    else if (!bond_weights.empty())
      bond_weights.resize(bond_weights.size() + stride(), 1.0); // restored weights, no field:
                                                                // a new bond is all particle
  }

  void
  BondHarmonic::weigh_bond(const std::size_t b, const ParticleSystem &system, const Box &box)
  {
    weigh_tuple(
        weight_field, topology, b, system, box, all_members<2>(), name(), blend, bond_weights);
  }


  void
  BondHarmonic::add_bond(std::uint32_t         id_a,
                         std::uint32_t         id_b,
                         double                rest_length,
                         const ParticleSystem &system,
                         const Box            &box)
  {
    add_bond(id_a, id_b, rest_length);
    if (weight_field)
      weigh_bond(topology.size() - 1, system, box);
  }

  void
  BondHarmonic::set_weight_field(const WeightField    &field,
                                 const ParticleSystem &system,
                                 const Box            &box,
                                 const Blending        blending)
  {
    weight_field    = field;
    blend           = blending;
    pending_weights = false;
    bond_weights = blended_weights(field, topology, system, box, all_members<2>(), name(), blend);
  }

  void
  BondHarmonic::weigh_pending(const ParticleSystem &system, const Box &box)
  {
    // Only a checkpoint written between the add and the next compute() holds a pending weight.
    if (!weight_field)
      throw std::logic_error(name() + ": a bond waits for its weight but no weight field is set "
                                      "(set it before reading the checkpoint)");
    for (std::size_t b = 0; b < topology.size(); ++b)
      if (std::isnan(bond_weights[stride() * b]))
        weigh_bond(b, system, box);
    pending_weights = false;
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
    compact_weights(
        bond_weights, [&](std::size_t b) { return keep[b] != 0; }, stride());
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
    if (pending_weights)
      weigh_pending(context.system, context.box);
    const bool weighted = !bond_weights.empty();
    const bool by_end   = weighted && blend == Blending::force;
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
        Eigen::Vector3d       f = -2 * k * (r - r0[b]) * e;
        if (by_end)
          {
            const double          wi = bond_weights[2 * b], wj = bond_weights[2 * b + 1];
            const Eigen::Vector3d fi = wi * f, fj = -wj * f;
            forces.add(i, fi[0], fi[1], fi[2]);
            forces.add(j, fj[0], fj[1], fj[2]);
            tally_tuple<2>(context,
                           {{i, j}},
                           {{Eigen::Vector3d::Zero(), -d}},
                           {{fi, fj}},
                           0.5 * (wi + wj) * bond_energy(k, r0[b], r));
            continue;
          }
        if (weighted)
          f *= bond_weights[b];
        forces.add(i, f[0], f[1], f[2]);
        forces.add(j, -f[0], -f[1], -f[2]);
        tally_tuple<2>(context,
                       {{i, j}},
                       {{Eigen::Vector3d::Zero(), -d}},
                       {{f, -f}},
                       weighted ? bond_weights[b] * bond_energy(k, r0[b], r)
                                : bond_energy(k, r0[b], r));
      }
  }

  void
  BondHarmonic::write_state(io::Hdf5File &file, const std::string &group) const
  {
    topology.write(file, group + "bonds");
    file.write(group + "rest_lengths", r0);
    write_weights(file,
                  group + (blend == Blending::force ? "bond_end_weights" : "bond_weights"),
                  bond_weights);
  }

  void
  BondHarmonic::read_state(const io::Hdf5File &file, const std::string &group)
  {
    topology.read(file, group + "bonds");
    r0 = file.read<double>(group + "rest_lengths");
    if (r0.size() != topology.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               " rest lengths do not match the bonds");
    // The blending is the one set before the read (set_weight_field), as the field is.
    bond_weights = read_blended_weights(
        file, group + "bond_weights", group + "bond_end_weights", topology.size(), 2, blend);
    // A checkpoint of an unweighted run read with a field set: its bonds stay at weight 1, the
    // bonds added from now on are weighed.
    if (bond_weights.empty() && weight_field)
      bond_weights.assign(stride() * topology.size(), 1.0);
    pending_weights = false;
    for (const double w : bond_weights)
      pending_weights = pending_weights || std::isnan(w);
  }
} // namespace cellmech::particles::cytoskeleton
