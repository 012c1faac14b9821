#pragma once
// Cell lists plus a full Verlet list with a skin. "Full": every interacting pair appears in the
// lists of both partners, so each thread writes only the forces of its own particles (no races, no
// per-thread force copies). The list is rebuilt only when the largest displacement since the last
// build could bring an unlisted pair inside its cutoff. Pairs whose species entry is inactive, and
// pairs of two driven particles, are never listed.
//
// The list lives in "sorted slots": at each build the particles are ordered by cell (order()[slot]
// is the particle index), so that the neighbours of a particle are a few contiguous runs of slots.
// The kernels read positions and velocities copied into that order every step (KernelState), and
// the particle arrays themselves are never permuted.

#include "particles/core/box.h"
#include "particles/core/particle_system.h"

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace cellmech::particles
{
  /// An allocator that leaves new elements uninitialised: the list build grows its rows by the
  /// number of candidates and fills only the accepted ones, and zeroing the rest each time was a
  /// measurable part of a build.
  template <typename T>
  struct UninitialisedAllocator : std::allocator<T>
  {
    template <typename U>
    struct rebind
    {
      using other = UninitialisedAllocator<U>;
    };
    UninitialisedAllocator() = default;
    template <typename U>
    UninitialisedAllocator(const UninitialisedAllocator<U> &)
    {
    }
    template <typename U>
    void
    construct(U *)
    {
    }
    template <typename U, typename... Args>
    void
    construct(U *p, Args &&...args)
    {
      ::new (static_cast<void *>(p)) U(std::forward<Args>(args)...);
    }
  };

  using IndexRow = std::vector<std::uint32_t, UninitialisedAllocator<std::uint32_t>>;

  /// Which species pairs interact, and within which cutoff (symmetric, n_species x n_species).
  class PairCutoffTable
  {
  public:
    explicit PairCutoffTable(std::size_t n_species = 0)
        : n(n_species)
        , cutoff(n_species * n_species, 0.0)
    {
    }

    void
    set(std::size_t a, std::size_t b, double rc)
    {
      cutoff[a * n + b] = rc;
      cutoff[b * n + a] = rc;
    }
    double
    get(std::size_t a, std::size_t b) const
    {
      return cutoff[a * n + b];
    }
    bool
    active(std::size_t a, std::size_t b) const
    {
      return cutoff[a * n + b] > 0;
    }
    double
    max_cutoff() const;
    double
    min_active_cutoff() const;
    std::size_t
    n_species() const
    {
      return n;
    }

  private:
    std::size_t         n;
    std::vector<double> cutoff;
  };

  class NeighbourList
  {
  public:
    NeighbourList(PairCutoffTable cutoffs, double skin);

    /// Whether some particle moved far enough since the last build (or there was none) that an
    /// unlisted pair could now interact.
    bool
    needs_rebuild(const ParticleSystem &system, const Box &box, double time) const;

    /// Unconditional rebuild.
    void
    build(const ParticleSystem &system, const Box &box, double time);

    /// The cell order of the last build (see above): apply it with ParticleSystem::permute().
    const std::vector<std::uint32_t> &
    order() const
    {
      return cell_particles;
    }

    /// Neighbours of particle i (after the reordering): neighbours()[row_begins()[i]] up to, not
    /// including, [row_ends()[i]]. Rows of consecutive particles are consecutive except at the
    /// boundaries of the blocks that the build hands to threads, where unused slots may lie
    /// between. The neighbour_filter::simd_slack entries past any row's end are particle indices
    /// too (of the next row, or 0), so that a SIMD kernel may read a whole vector of a row's tail
    /// and use every lane as an index.
    const std::vector<std::uint32_t> &
    row_begins() const
    {
      return row_begin;
    }
    const std::vector<std::uint32_t> &
    row_ends() const
    {
      return row_end;
    }
    const IndexRow &
    neighbours() const
    {
      return list_neighbours;
    }
    /// Length of the longest neighbour row (kernels size their scratch by it).
    std::size_t
    max_row() const
    {
      return longest_row;
    }
    /// Number of listed neighbours, summed over all particles.
    std::size_t
    n_entries() const
    {
      return entries;
    }
    std::uint64_t
    n_builds() const
    {
      return builds;
    }
    const PairCutoffTable &
    cutoffs() const
    {
      return cutoff_table;
    }
    double
    skin() const
    {
      return skin_width;
    }

    /// Bytes held by the lists (for the memory report).
    std::size_t
    memory_bytes() const;

  private:
    PairCutoffTable cutoff_table;
    double          skin_width;

    std::vector<std::uint32_t> row_begin, row_end;
    IndexRow                   list_neighbours;
    std::size_t                entries = 0;

    // Cell structure of the last build.
    std::vector<std::uint32_t> cell_start, cell_particles;

    // Working arrays of a build, kept between builds.
    struct Scratch
    {
      std::vector<std::uint32_t> cell_of;
      std::vector<float>         x, y, z;
      std::vector<std::uint8_t>  species, driven;
      // Per block of particles: the slots it used in the last build (its room in this one is
      // sized from them), where its room starts, and the rows of a block that outgrew its room.
      std::vector<std::uint32_t> block_used, block_room;
      std::vector<IndexRow>      block_overflow;
    } scratch;

    // Neighbour-cell runs of the grid of the last build (kept while the grid stays the same).
    std::array<int, 4>         cached_grid{{-1, -1, -1, -1}};
    std::vector<std::uint32_t> cell_run_offsets, cell_runs;

    // Positions at the last build (in the new order), and the Lees-Edwards offset then.
    std::vector<float> built_x, built_y, built_z;
    double             built_offset = 0;
    std::uint64_t      builds       = 0;
    std::uint32_t      longest_row  = 0;
  };
} // namespace cellmech::particles
