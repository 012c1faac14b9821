#pragma once
// A weight field w(x) in [0, 1] that scales the particle interactions where it is set (a coupled
// run blends the particle and continuum descriptions across a shell; the particle side only sees a
// field). A bonded term evaluates w once per tuple, at the tuple's centre in the positions of the
// moment it is given the field (the reference state), and from then on multiplies every
// contribution of that tuple (forces, energy, virial) by the stored value: a weight that moved
// with the particles would add a force -U grad w that no potential of the particle model has.
// Under force blending (Blending::force) it evaluates w once per member instead, at the member's
// reference position, and multiplies the force on that member by it. A term without a field
// keeps an empty weight vector and runs its unweighted code unchanged.
//
// Per-tuple weights are stored in the order of the term's Topology, whose tuples are ordered by
// id and never move when the particles are reordered (only the index cache is refreshed), so the
// weights follow their tuples through every reorder; a term that removes tuples compacts its
// weights alongside (compact_weights).

#include "particles/core/box.h"
#include "particles/core/particle_system.h"
#include "particles/core/topology.h"
#include "particles/io/hdf5_file.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellmech::particles
{
  /// w(x), expected in [0, 1]; an empty function means no weighting.
  using WeightField = std::function<double(const Eigen::Vector3d &)>;

  /// How a weight field enters a bonded term (Badia et al. 2008 name the two blendings).
  enum class Blending
  {
    /// Each tuple's forces, energy and virial times w at the tuple's centre: still a potential,
    /// but where w varies an affine deformation leaves a ghost force (sum_j (w_ij - w_i) f_ij on
    /// particle i, about V sigma grad w).
    energy,
    /// The force a tuple puts on each member times w at that member: exact for an affine
    /// deformation wherever w varies (the unweighted forces on a particle with all its
    /// neighbours cancel), at the price of a potential (none describes it) and of Newton's third
    /// law inside the shell. The energy and virial tallies of a tuple then use its members' mean
    /// weight and the weighted forces: bookkeeping, not a potential's.
    force
  };

  /// The mean position of `members` (positions in `indices`) of a tuple, each taken by the minimum
  /// image from the first member, so that a tuple wrapped around a periodic box has its true
  /// centre (which may then lie just outside the box).
  template <std::size_t N, std::size_t M>
  Eigen::Vector3d
  tuple_centre(const ParticleSystem               &system,
               const Box                          &box,
               const std::array<std::uint32_t, N> &indices,
               const std::array<std::size_t, M>   &members)
  {
    const std::uint32_t   o = indices[members[0]];
    const Eigen::Vector3d origin(system.x[o], system.y[o], system.z[o]);
    Eigen::Vector3d       sum = Eigen::Vector3d::Zero();
    for (std::size_t k = 1; k < M; ++k)
      {
        const std::uint32_t i  = indices[members[k]];
        double              dx = system.x[i] - system.x[o], dy = system.y[i] - system.y[o],
               dz = system.z[i] - system.z[o], dv = 0;
        box.minimum_image(dx, dy, dz, dv, system.time);
        sum += Eigen::Vector3d(dx, dy, dz);
      }
    return origin + sum / static_cast<double>(M);
  }

  /// w at a checked value: finite and in [0, 1] (a weight outside would turn a potential upside
  /// down or amplify it, which no blending means).
  inline double
  checked_weight(const WeightField &field, const Eigen::Vector3d &x, const std::string &term)
  {
    const double w = field(x);
    if (!(w >= 0 && w <= 1))
      throw std::invalid_argument(term + ": the weight field gives " + std::to_string(w) + " at (" +
                                  std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " +
                                  std::to_string(x[2]) + "), outside [0, 1]");
    return w;
  }

  /// The weights of tuple k of `topology` from the current positions, into its slot of `w`:
  /// w[k] at the centre of its `members` (energy blending: all of them for a bond, an angle or a
  /// triangle; the shared edge of a dihedral), or w[N k + c] at member c (force blending).
  template <std::size_t N, std::size_t M>
  void
  weigh_tuple(const WeightField                &field,
              const Topology<N>                &topology,
              std::size_t                       k,
              const ParticleSystem             &system,
              const Box                        &box,
              const std::array<std::size_t, M> &members,
              const std::string                &term,
              Blending                          blending,
              std::vector<double>              &w)
  {
    std::array<std::uint32_t, N> indices;
    for (std::size_t c = 0; c < N; ++c)
      indices[c] = system.index(topology.ids(k)[c]);
    if (blending == Blending::energy)
      {
        w[k] = checked_weight(field, tuple_centre<N, M>(system, box, indices, members), term);
        return;
      }
    for (std::size_t c = 0; c < N; ++c)
      w[N * k + c] = checked_weight(
          field,
          Eigen::Vector3d(system.x[indices[c]], system.y[indices[c]], system.z[indices[c]]),
          term);
  }

  /// A term's weights under `blending` (weigh_tuple for every tuple: one a tuple, or N); none
  /// for an empty field.
  template <std::size_t N, std::size_t M>
  std::vector<double>
  blended_weights(const WeightField                &field,
                  const Topology<N>                &topology,
                  const ParticleSystem             &system,
                  const Box                        &box,
                  const std::array<std::size_t, M> &members,
                  const std::string                &term,
                  Blending                          blending)
  {
    if (!field)
      return {};
    std::vector<double> w((blending == Blending::force ? N : 1) * topology.size());
    for (std::size_t k = 0; k < topology.size(); ++k)
      weigh_tuple(field, topology, k, system, box, members, term, blending, w);
    return w;
  }

  /// The weight of every tuple of `topology` at the centre of its `members` (energy blending).
  template <std::size_t N, std::size_t M>
  std::vector<double>
  tuple_weights(const WeightField                &field,
                const Topology<N>                &topology,
                const ParticleSystem             &system,
                const Box                        &box,
                const std::array<std::size_t, M> &members,
                const std::string                &term)
  {
    return blended_weights(field, topology, system, box, members, term, Blending::energy);
  }

  /// All members of an N-tuple: {0, 1, ..., N - 1}.
  template <std::size_t N>
  constexpr std::array<std::size_t, N>
  all_members()
  {
    std::array<std::size_t, N> m{};
    for (std::size_t k = 0; k < N; ++k)
      m[k] = k;
    return m;
  }

  /// Drop the weights of the removed tuples (keep[k] false), in step with Topology::keep_if; an
  /// empty (unweighted) vector stays empty.
  /// `stride` weights a tuple (1, or N for member weights).
  template <typename Keep>
  void
  compact_weights(std::vector<double> &weights, Keep keep, std::size_t stride = 1)
  {
    if (weights.empty())
      return;
    std::size_t out = 0;
    for (std::size_t k = 0; k < weights.size() / stride; ++k)
      if (keep(k))
        for (std::size_t c = 0; c < stride; ++c)
          weights[out++] = weights[stride * k + c];
    weights.resize(out);
  }

  /// Checkpoint of per-tuple weights: written only when the term is weighted, so that the
  /// checkpoints of unweighted runs are unchanged.
  inline void
  write_weights(io::Hdf5File &file, const std::string &name, const std::vector<double> &weights)
  {
    if (!weights.empty())
      file.write(name, weights);
  }

  /// Whether a checkpoint holds dataset `name`, each group on its path checked first: a term that
  /// never wrote state has no group at all, and H5Lexists need not tolerate a missing
  /// intermediate group.
  inline bool
  has_dataset(const io::Hdf5File &file, const std::string &name)
  {
    for (std::size_t slash = name.find('/'); slash != std::string::npos;
         slash             = name.find('/', slash + 1))
      if (!file.has(name.substr(0, slash)))
        return false;
    return file.has(name);
  }

  /// The weights of a checkpoint for `n_tuples` tuples; none (unweighted) where the checkpoint
  /// holds none, since it is the state of the run that wrote it.
  inline std::vector<double>
  read_weights(const io::Hdf5File &file,
               const std::string  &name,
               std::size_t         n_tuples,
               std::size_t         stride = 1)
  {
    if (!has_dataset(file, name))
      return {};
    auto w = file.read<double>(name);
    if (w.size() != stride * n_tuples)
      throw std::runtime_error(file.path().string() + ": " + name + " holds " +
                               std::to_string(w.size()) + " weights for " +
                               std::to_string(n_tuples) + " tuples");
    return w;
  }

  /// The checkpoint's weights of a term set for `blending`: dataset `energy_name` (one a tuple) or
  /// `force_name` (`members` a tuple); none where it holds neither (an unweighted run). A
  /// checkpoint written under the other blending is refused: its weights sit elsewhere.
  inline std::vector<double>
  read_blended_weights(const io::Hdf5File &file,
                       const std::string  &energy_name,
                       const std::string  &force_name,
                       std::size_t         n_tuples,
                       std::size_t         members,
                       Blending            blending)
  {
    const bool by_member = has_dataset(file, force_name);
    if (by_member != (blending == Blending::force) && (by_member || has_dataset(file, energy_name)))
      throw std::runtime_error(
          file.path().string() + ": " + (by_member ? force_name : energy_name) + " holds " +
          (by_member ? "force" : "energy") + "-blended weights, the term is set for " +
          (by_member ? "energy" : "force") + " blending");
    return blending == Blending::force ? read_weights(file, force_name, n_tuples, members)
                                       : read_weights(file, energy_name, n_tuples);
  }

  /// Force blending: the forces of tuple k on its N members, each times the member's weight
  /// (weights N a tuple); returns the members' mean weight (the factor of the tuple's tallied
  /// energy).
  template <std::size_t N>
  double
  weigh_members(std::array<Eigen::Vector3d, N> &f, const std::vector<double> &w, std::size_t k)
  {
    double mean = 0;
    for (std::size_t c = 0; c < N; ++c)
      {
        f[c] *= w[N * k + c];
        mean += w[N * k + c] / N;
      }
    return mean;
  }
} // namespace cellmech::particles
