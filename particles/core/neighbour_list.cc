#include "particles/core/neighbour_list.h"

#include "particles/core/neighbour_filter.h"
#include "particles/core/simd_target.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cellmech::particles
{
  double
  PairCutoffTable::max_cutoff() const
  {
    double m = 0;
    for (const double c : cutoff)
      m = std::max(m, c);
    return m;
  }

  double
  PairCutoffTable::min_active_cutoff() const
  {
    double m = 0;
    for (const double c : cutoff)
      if (c > 0)
        m = (m == 0) ? c : std::min(m, c);
    return m;
  }

  NeighbourList::NeighbourList(PairCutoffTable cutoffs, double skin)
      : cutoff_table(std::move(cutoffs))
      , skin_width(skin)
  {
    if (!(skin_width >= 0))
      throw std::invalid_argument("the neighbour-list skin must be non-negative");
  }

  std::size_t
  NeighbourList::memory_bytes() const
  {
    const std::size_t scratch_entries =
        scratch.cell_of.capacity() + scratch.block_used.capacity() + scratch.block_room.capacity();
    return (row_begin.capacity() + row_end.capacity() + list_neighbours.capacity() +
            cell_start.capacity() + cell_particles.capacity() + scratch_entries) *
               sizeof(std::uint32_t) +
           (scratch.x.capacity() + scratch.y.capacity() + scratch.z.capacity()) * sizeof(float) +
           scratch.species.capacity() + scratch.driven.capacity() +
           (built_x.capacity() + built_y.capacity() + built_z.capacity()) * sizeof(float);
  }

  bool
  NeighbourList::needs_rebuild(const ParticleSystem &system, const Box &box, double time) const
  {
    const std::size_t n = system.size();
    if (builds == 0 || built_x.size() != n)
      return true;
    const auto  &L         = box.lengths();
    const auto  &periodic  = box.periodic();
    const double half_x    = 0.5 * L[0];
    const double half_y    = 0.5 * L[1];
    const double half_z    = 0.5 * L[2];
    double       max_disp2 = 0;
#pragma omp parallel for reduction(max : max_disp2) schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      {
        // A periodic wrap since the last build shows up as a jump of about one box length.
        double dx = system.x[i] - built_x[i];
        double dy = system.y[i] - built_y[i];
        double dz = system.z[i] - built_z[i];
        if (periodic[0] && std::abs(dx) > half_x)
          dx -= std::copysign(L[0], dx);
        if (periodic[1] && std::abs(dy) > half_y)
          dy -= std::copysign(L[1], dy);
        if (periodic[2] && std::abs(dz) > half_z)
          dz -= std::copysign(L[2], dz);
        max_disp2 = std::max(max_disp2, dx * dx + dy * dy + dz * dz);
      }
    double allowance = 2 * std::sqrt(max_disp2);
    if (box.lees_edwards_mode() != LeesEdwardsMode::none)
      {
        // Pairs across the sliding boundary also move apart with the image offset; a particle that
        // crossed the y boundary moved by the offset in x, which the wrap test above does not undo,
        // so it triggers a rebuild by itself.
        double d = std::abs(box.image_offset(time) - built_offset);
        d        = std::min(d, L[0] - d);
        allowance += d;
      }
    return allowance >= skin_width;
  }

  void
  NeighbourList::build(const ParticleSystem &system, const Box &box, double time)
  {
    apply_simd_target_environment_once();
    const std::size_t n = system.size();
    if (system.species_table().size() != cutoff_table.n_species())
      throw std::logic_error("neighbour list: cutoff table does not match the species table");
    const double reach = cutoff_table.max_cutoff() + skin_width;
    const auto  &L     = box.lengths();
    const auto  &per   = box.periodic();
    const bool   le    = box.lees_edwards_mode() != LeesEdwardsMode::none;

    // Cell grid: the box in periodic directions, the particles' bounding box in open ones.
    std::array<double, 3>                            lo{}, extent{};
    std::array<int, 3>                               nc{};
    const std::array<const std::vector<double> *, 3> pos = {{&system.x, &system.y, &system.z}};
    for (unsigned int d = 0; d < 3; ++d)
      {
        if (per[d])
          {
            if (L[d] < 2 * reach)
              throw std::invalid_argument("box length " + std::to_string(L[d]) +
                                          " is shorter than two cutoffs plus skins (" +
                                          std::to_string(2 * reach) + ")");
            lo[d]     = 0;
            extent[d] = L[d];
          }
        else
          {
            double mn = 0, mx = 0;
            if (n > 0)
              {
                const auto [a, b] = std::minmax_element(pos[d]->begin(), pos[d]->end());
                mn                = *a;
                mx                = *b;
              }
            lo[d]     = mn;
            extent[d] = std::max(mx - mn, 1e-12);
          }
        // Bounded for very sparse open scenes (a probe far above a cell).
        nc[d] = std::clamp(static_cast<int>(std::floor(extent[d] / reach)), 1, 1024);
      }
    const std::size_t     n_cells = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
    std::array<double, 3> inv_cell{};
    for (unsigned int d = 0; d < 3; ++d)
      inv_cell[d] = nc[d] / extent[d];
    auto cell_coordinate = [&](unsigned int d, double p) {
      const int c = static_cast<int>(std::floor((p - lo[d]) * inv_cell[d]));
      return std::clamp(c, 0, nc[d] - 1);
    };
    auto cell_index = [&](int x, int y, int z) {
      return static_cast<std::uint32_t>((static_cast<std::size_t>(z) * nc[1] + y) * nc[0] + x);
    };

    // Counting sort of the particles into cells: cell_particles becomes the new order.
    // Scratch arrays live in the object: allocating them anew at every build costs page faults.
    auto &cell_of = scratch.cell_of;
    cell_of.resize(n);
    cell_start.assign(n_cells + 1, 0);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      cell_of[i] = cell_index(cell_coordinate(0, system.x[i]),
                              cell_coordinate(1, system.y[i]),
                              cell_coordinate(2, system.z[i]));
    for (std::size_t i = 0; i < n; ++i)
      ++cell_start[cell_of[i] + 1];
    for (std::size_t c = 0; c < n_cells; ++c)
      cell_start[c + 1] += cell_start[c];
    cell_particles.resize(n);
    {
      // In id order within a cell: the new order depends on the positions alone, not on the
      // order before, so that a run restarted from a checkpoint (whose particles come back in id
      // order) sums its energies and virials in the order of the uninterrupted run.
      std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t k = 0; k < n; ++k)
        {
          const std::uint32_t i              = system.index_of_id[k];
          cell_particles[fill[cell_of[i]]++] = i;
        }
    }

    // Slot-ordered copies for the distance tests.
    auto &sx = scratch.x, &sy = scratch.y, &sz = scratch.z;
    auto &s_species = scratch.species, &s_driven = scratch.driven;
    // The SIMD filter reads whole vectors: room past the last slot.
    sx.resize(n + neighbour_filter::simd_slack), sy.resize(n + neighbour_filter::simd_slack),
        sz.resize(n + neighbour_filter::simd_slack);
    s_species.resize(n), s_driven.resize(n);
    bool any_driven = false;
#pragma omp parallel for schedule(static) reduction(|| : any_driven)
    for (std::size_t k = 0; k < n; ++k)
      {
        const std::uint32_t i = cell_particles[k];
        sx[k]                 = static_cast<float>(system.x[i]);
        sy[k]                 = static_cast<float>(system.y[i]);
        sz[k]                 = static_cast<float>(system.z[i]);
        s_species[k]          = system.species[i];
        s_driven[k]           = system.mobility[i] == Mobility::driven;
        any_driven            = any_driven || s_driven[k];
      }

    // For each cell, the runs of its neighbour cells: ranges of consecutive cell indices. They
    // depend only on the grid, so they are kept until the grid changes. Neighbour cells are
    // deduplicated (a periodic direction with fewer than three cells would visit a cell twice).
    // Across the Lees-Edwards boundary the images slide in x, so the whole x row of the facing
    // layer is taken.
    const std::array<int, 4> grid_key = {
        {nc[0],
         nc[1],
         nc[2],
         (per[0] ? 1 : 0) | (per[1] ? 2 : 0) | (per[2] ? 4 : 0) | (le ? 8 : 0)}};
    if (grid_key != cached_grid)
      {
        cached_grid = grid_key;
        cell_run_offsets.assign(n_cells + 1, 0);
        cell_runs.clear();
        std::vector<std::uint32_t> cells;
        for (int cz = 0; cz < nc[2]; ++cz)
          for (int cy = 0; cy < nc[1]; ++cy)
            for (int cx = 0; cx < nc[0]; ++cx)
              {
                cells.clear();
                for (int dz = -1; dz <= 1; ++dz)
                  for (int dy = -1; dy <= 1; ++dy)
                    {
                      int  y = cy + dy, z = cz + dz;
                      bool crossed = false;
                      if (y < 0 || y >= nc[1])
                        {
                          if (!per[1])
                            continue;
                          crossed = true;
                          y       = (y + nc[1]) % nc[1];
                        }
                      if (z < 0 || z >= nc[2])
                        {
                          if (!per[2])
                            continue;
                          z = (z + nc[2]) % nc[2];
                        }
                      if (crossed && le)
                        {
                          for (int x = 0; x < nc[0]; ++x)
                            cells.push_back(cell_index(x, y, z));
                          continue;
                        }
                      for (int dx = -1; dx <= 1; ++dx)
                        {
                          int x = cx + dx;
                          if (x < 0 || x >= nc[0])
                            {
                              if (!per[0])
                                continue;
                              x = (x + nc[0]) % nc[0];
                            }
                          cells.push_back(cell_index(x, y, z));
                        }
                    }
                std::sort(cells.begin(), cells.end());
                cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
                for (std::size_t k = 0; k < cells.size();)
                  {
                    std::size_t e = k;
                    while (e + 1 < cells.size() && cells[e + 1] == cells[e] + 1)
                      ++e;
                    cell_runs.push_back(cells[k]);
                    cell_runs.push_back(cells[e] + 1);
                    k = e + 1;
                  }
                cell_run_offsets[cell_index(cx, cy, cz) + 1] =
                    static_cast<std::uint32_t>(cell_runs.size());
              }
      }

    // Squared list radius per species pair; 0 marks inactive pairs. The candidate test uses the
    // largest radius (slightly enlarged for single-precision positions); species and mobility rules
    // are applied to the candidates.
    const std::size_t   ns = cutoff_table.n_species();
    std::vector<double> list_radius2(ns * ns, 0.0);
    bool                uniform          = true;
    double              reference_cutoff = -1;
    for (std::size_t a = 0; a < ns; ++a)
      for (std::size_t b = 0; b < ns; ++b)
        {
          if (cutoff_table.active(a, b))
            list_radius2[a * ns + b] = std::pow(cutoff_table.get(a, b) + skin_width, 2);
          // Species without particles do not make the list build take the general path.
          if (system.population(static_cast<SpeciesIndex>(a)) == 0 ||
              system.population(static_cast<SpeciesIndex>(b)) == 0)
            continue;
          if (reference_cutoff < 0)
            reference_cutoff = cutoff_table.get(a, b);
          uniform =
              uniform && cutoff_table.get(a, b) == reference_cutoff && cutoff_table.active(a, b);
        }
    const bool  plain   = uniform && !any_driven;
    const float r2_test = static_cast<float>(reach * reach * (1 + 1e-5));

    neighbour_filter::Geometry g{};
    for (unsigned int d = 0; d < 3; ++d)
      {
        g.length[d]     = static_cast<float>(L[d]);
        g.inv_length[d] = static_cast<float>(box.inverse_periodic_lengths()[d]);
      }
    const double offset = le ? box.image_offset(time) : 0.0;
    g.le_offset         = static_cast<float>(offset);

    // Blocks of consecutive particles (in the new order), a contiguous range of them per thread.
    // Each block writes its rows straight into its own room of the list, sized from what it used in
    // the last build plus an eighth; a block that outgrows its room is listed again into a row of
    // its own and appended at the end. The list is the same for any thread count and schedule.
    constexpr std::size_t block    = 1024;
    const std::size_t     n_blocks = (n + block - 1) / block;
    auto                 &used     = scratch.block_used;
    auto                 &room     = scratch.block_room;
    auto                 &overflow = scratch.block_overflow;
    if (used.size() != n_blocks)
      used.assign(n_blocks, 32 * block); // no history yet: about 27 entries per particle in a fluid
    room.resize(n_blocks + 1);
    room[0] = 0;
    for (std::size_t b = 0; b < n_blocks; ++b)
      room[b + 1] = room[b] + used[b] + used[b] / 8 + 512; // 512: the candidates of a last particle
    // A list that needs much less room than it holds (the first build's guess was generous, or
    // the scene thinned out) gives the memory back.
    if (list_neighbours.capacity() > room[n_blocks] + room[n_blocks] / 16)
      IndexRow().swap(list_neighbours);
    // The pair kernel loads whole vectors of a row, so even the last row needs room behind it.
    list_neighbours.resize(room[n_blocks] + neighbour_filter::simd_slack);
    overflow.resize(n_blocks);
    row_begin.resize(n);
    row_end.resize(n);

    // Lists particles [k0, k1) from slot base on: into the list up to slot limit, or into *grow
    // (which grows as needed) when grow is set. Returns the slots used, or -1 when the rows do not
    // fit below limit.
    auto list_block = [&](std::size_t   k0,
                          std::size_t   k1,
                          IndexRow     *grow,
                          std::uint32_t base,
                          std::uint32_t limit) -> long {
      std::vector<std::uint32_t> slot_runs;
      std::uint32_t              current_cell = std::numeric_limits<std::uint32_t>::max();
      std::uint32_t              candidates   = 0;
      std::uint32_t              at           = base;
      for (std::size_t k = k0; k < k1; ++k)
        {
          const std::uint32_t c = cell_of[cell_particles[k]];
          if (c != current_cell)
            {
              // Slot runs of this cell's neighbourhood (particles of a cell are consecutive slots).
              current_cell = c;
              slot_runs.clear();
              candidates = 0;
              for (std::uint32_t r = cell_run_offsets[c]; r < cell_run_offsets[c + 1]; r += 2)
                {
                  const std::uint32_t b = cell_start[cell_runs[r]],
                                      e = cell_start[cell_runs[r + 1]];
                  if (e > b)
                    {
                      slot_runs.push_back(b);
                      slot_runs.push_back(e);
                      candidates += e - b;
                    }
                }
            }
          // Candidates are written straight behind the rows (with simd_slack slots of slack for
          // the SIMD stores) and then kept or dropped in place.
          std::uint32_t *out;
          if (grow)
            {
              if (grow->size() < at + candidates + neighbour_filter::simd_slack)
                grow->resize(std::max<std::size_t>(2 * grow->size(),
                                                   at + candidates + neighbour_filter::simd_slack));
              out = grow->data() + at;
            }
          else
            {
              if (at + candidates + neighbour_filter::simd_slack > limit)
                return -1;
              out = list_neighbours.data() + at;
            }
          const auto          runs = static_cast<std::uint32_t>(slot_runs.size() / 2);
          const std::uint32_t m    = neighbour_filter::filter(sx.data(),
                                                           sy.data(),
                                                           sz.data(),
                                                           slot_runs.data(),
                                                           runs,
                                                           static_cast<std::uint32_t>(k),
                                                           r2_test,
                                                           g,
                                                           out);
          std::uint32_t       kept = m;
          if (!plain)
            {
              kept = 0;
              for (std::uint32_t q = 0; q < m; ++q)
                {
                  const std::uint32_t j     = out[q];
                  const double        r2max = list_radius2[s_species[k] * ns + s_species[j]];
                  if (r2max == 0 || (s_driven[k] && s_driven[j]))
                    continue;
                  if (neighbour_filter::distance2(g, sx[k] - sx[j], sy[k] - sy[j], sz[k] - sz[j]) <
                      r2max * (1 + 1e-5))
                    out[kept++] = j;
                }
            }
          row_begin[k] = at;
          at += kept;
          row_end[k] = at;
        }
      // Behind the block's last row: indices a kernel may read past its end (the filter left
      // slots there that may lie past the last particle).
      std::uint32_t *tail = grow ? grow->data() + at : list_neighbours.data() + at;
      std::fill_n(tail, neighbour_filter::simd_slack, 0u);
      return static_cast<long>(at - base);
    };

    std::uint32_t longest = 0;
#pragma omp parallel for schedule(static) reduction(max : longest)
    for (std::size_t b = 0; b < n_blocks; ++b)
      {
        const std::size_t k0 = b * block, k1 = std::min(n, k0 + block);
        long              got = list_block(k0, k1, nullptr, room[b], room[b + 1]);
        if (got < 0)
          {
            // Listed again from its start, into a row of its own; the row offsets are moved to
            // the end of the list below.
            overflow[b].clear();
            got = list_block(k0, k1, &overflow[b], 0, 0);
          }
        used[b] = static_cast<std::uint32_t>(got);
        for (std::size_t k = k0; k < k1; ++k)
          longest = std::max(longest, row_end[k] - row_begin[k]);
      }
    longest_row = longest;
    entries     = 0;
    for (std::size_t b = 0; b < n_blocks; ++b)
      {
        entries += used[b];
        if (overflow[b].empty())
          continue;
        // Rare: this block grew by more than an eighth since the last build.
        const auto at = static_cast<std::uint32_t>(list_neighbours.size());
        list_neighbours.insert(
            list_neighbours.end(), overflow[b].begin(), overflow[b].begin() + used[b]);
        for (std::size_t k = b * block; k < std::min(n, (b + 1) * block); ++k)
          row_begin[k] += at, row_end[k] += at;
        IndexRow().swap(overflow[b]);
        list_neighbours.resize(list_neighbours.size() + neighbour_filter::simd_slack);
        std::fill_n(
            list_neighbours.end() - neighbour_filter::simd_slack, neighbour_filter::simd_slack, 0u);
      }
    built_x.resize(n), built_y.resize(n), built_z.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < n; ++k)
      {
        built_x[k] = sx[k];
        built_y[k] = sy[k];
        built_z[k] = sz[k];
      }
    built_offset = offset;
    ++builds;
  }
} // namespace cellmech::particles
