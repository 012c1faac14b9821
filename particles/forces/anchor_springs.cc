#include "particles/forces/anchor_springs.h"

#include "particles/forces/external_force_helpers.h"

#include <stdexcept>

namespace cellmech::particles
{
  AnchorSprings::AnchorSprings(std::string name, const double stiffness)
      : term_name(std::move(name))
      , spring_constant(stiffness)
  {
    if (!(stiffness > 0))
      throw std::invalid_argument(term_name + ": the spring constant must be positive");
  }

  void
  AnchorSprings::set_anchors(std::vector<std::uint32_t> ids, std::vector<Eigen::Vector3d> anchors)
  {
    if (anchors.size() != ids.size())
      throw std::invalid_argument(term_name + ": " + std::to_string(anchors.size()) +
                                  " anchors for " + std::to_string(ids.size()) + " particles");
    require_distinct_ids(ids, term_name);
    particle_ids  = std::move(ids);
    anchor_points = std::move(anchors);
  }

  void
  AnchorSprings::compute(const ForceContext &context, ForceBuffer &forces)
  {
    const ParticleSystem &s        = context.system;
    Eigen::Vector3d       reaction = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < particle_ids.size(); ++k)
      {
        require_particle(s, particle_ids[k], term_name);
        const std::size_t i = s.index(particle_ids[k]);
        // Unwrapped, as the anchor is: a particle that crossed a periodic boundary is still
        // tied to its own anchor, not to an image of it.
        const auto            x       = unwrapped_position(context, i);
        const Eigen::Vector3d stretch = Eigen::Vector3d(x[0], x[1], x[2]) - anchor_points[k];
        const Eigen::Vector3d f       = -spring_constant * stretch;
        forces.add(i, f[0], f[1], f[2]);
        reaction -= f;
        if (!context.tallies)
          continue;
        VirialTally &t = (*context.tallies)[context.bin_of ? (*context.bin_of)[i] : 0];
        t.energy += 0.5 * spring_constant * stretch.squaredNorm();
        tally_external_virial(t, x, f.data());
      }
    last_reaction = reaction;
  }

  void
  AnchorSprings::write_state(io::Hdf5File &file, const std::string &group) const
  {
    std::vector<double> points;
    for (const auto &a : anchor_points)
      points.insert(points.end(), {a.x(), a.y(), a.z()});
    file.write(group + "ids", particle_ids);
    file.write(group + "anchors", points);
  }

  void
  AnchorSprings::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const auto ids    = file.read<std::uint32_t>(group + "ids");
    const auto points = file.read<double>(group + "anchors");
    if (points.size() != 3 * ids.size())
      throw std::runtime_error(term_name + ": checkpoint group " + group + " is malformed");
    std::vector<Eigen::Vector3d> anchors;
    for (std::size_t k = 0; k < ids.size(); ++k)
      anchors.emplace_back(points[3 * k], points[3 * k + 1], points[3 * k + 2]);
    set_anchors(ids, std::move(anchors));
  }
} // namespace cellmech::particles
