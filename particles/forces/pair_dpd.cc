#include "particles/forces/pair_dpd.h"

#include "particles/core/parameter_error.h"
#include "particles/core/random.h"
#include "particles/core/simd_target.h"
#include "particles/forces/pair_dpd_kernel.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cellmech::particles
{
  namespace
  {
    /// "a/gamma/rc" or "none".
    DpdCoefficients
    parse_coefficients(const std::string &text, const std::string &context)
    {
      const std::string t = dealii::Utilities::trim(text);
      if (t == "none")
        return {};
      DpdCoefficients    c;
      std::istringstream in(t);
      char               s1 = 0, s2 = 0;
      if (!(in >> c.a >> s1 >> c.gamma >> s2 >> c.rc) || s1 != '/' || s2 != '/' ||
          !(in >> std::ws).eof())
        throw ParameterError("Pair DPD/Interactions",
                             context + ": expected 'a/gamma/rc' or 'none', got '" + t + "'");
      if (!(c.rc > 0) || !(c.gamma >= 0) || !std::isfinite(c.a))
        throw ParameterError("Pair DPD/Interactions",
                             context + ": needs rc > 0 and gamma >= 0, got '" + t + "'");
      return c;
    }
  } // namespace

  void
  PairDpd::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Pair DPD");
    prm.declare_entry("kBT",
                      "1.0",
                      dealii::Patterns::Double(0.0),
                      "[energy] Thermal energy of the DPD thermostat; sigma^2 = 2 gamma kBT.");
    prm.declare_entry(
        "Thermal noise",
        "true",
        dealii::Patterns::Bool(),
        "false: the random forces of every thermostat of the scene (DPD pairs, membrane viscous "
        "bonds, Langevin friction, the handshake's friction) are off and their frictions stay; kBT "
        "keeps its place in the WLC springs and the binding kinetics. The noise-free limit, for "
        "deterministic convergence studies: with the binding kinetics off too, Integrator/Seed "
        "changes nothing and a run is one sample of its network (docs/model.md).");
    prm.declare_entry("Interactions",
                      "",
                      dealii::Patterns::Anything(),
                      "[a: energy/length, gamma: mass/time, rc: length] Species-pair table: "
                      "'A-B: a/gamma/rc; C-D: none; ...' (paper Table 2 notation). A pair marked "
                      "'none' is never visited by the neighbour search.");
    prm.declare_entry(
        "Default interaction",
        "required",
        dealii::Patterns::Anything(),
        "Coefficients 'a/gamma/rc' or 'none' for species pairs the table does not list; "
        "'required' makes an unlisted pair an error.");
    prm.leave_subsection();
  }

  void
  PairDpd::Parameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Pair DPD");
    kBT                 = prm.get_double("kBT");
    thermal_noise       = prm.get_bool("Thermal noise");
    interactions        = prm.get("Interactions");
    default_interaction = dealii::Utilities::trim(prm.get("Default interaction"));
    prm.leave_subsection();
  }

  PairDpd::PairDpd(const Parameters &parameters, const SpeciesTable &species)
      : kBT(parameters.noise_kBT())
      , n_species(species.size())
      , table(species.size() * species.size())
  {
    std::vector<bool> given(table.size(), false);
    std::stringstream entries(parameters.interactions);
    std::string       entry;
    while (std::getline(entries, entry, ';'))
      {
        entry = dealii::Utilities::trim(entry);
        if (entry.empty())
          continue;
        const auto colon = entry.find(':');
        const auto dash  = entry.find('-');
        if (colon == std::string::npos || dash == std::string::npos || dash > colon)
          throw ParameterError("Pair DPD/Interactions",
                               "entry '" + entry + "' is not of the form 'A-B: a/gamma/rc'");
        const std::string name_a = dealii::Utilities::trim(entry.substr(0, dash));
        const std::string name_b =
            dealii::Utilities::trim(entry.substr(dash + 1, colon - dash - 1));
        for (const auto &nm : {name_a, name_b})
          if (!species.contains(nm))
            throw ParameterError("Pair DPD/Interactions",
                                 "unknown species '" + nm + "' in '" + entry + "'");
        const std::size_t a = species.index(name_a), b = species.index(name_b);
        if (given[a * n_species + b])
          throw ParameterError("Pair DPD/Interactions",
                               "pair " + name_a + "-" + name_b + " is listed twice");
        const DpdCoefficients c =
            parse_coefficients(entry.substr(colon + 1), name_a + "-" + name_b);
        table[a * n_species + b] = table[b * n_species + a] = c;
        given[a * n_species + b] = given[b * n_species + a] = true;
      }
    for (std::size_t a = 0; a < n_species; ++a)
      for (std::size_t b = a; b < n_species; ++b)
        if (!given[a * n_species + b])
          {
            const std::string pair = species.name(a) + "-" + species.name(b);
            if (parameters.default_interaction == "required")
              throw ParameterError("Pair DPD/Interactions", "no entry for species pair " + pair);
            table[a * n_species + b] = table[b * n_species + a] =
                parse_coefficients(parameters.default_interaction, "default for " + pair);
          }
  }

  PairDpd::PairDpd(double                       temperature,
                   std::size_t                  species_count,
                   std::vector<DpdCoefficients> coefficients)
      : kBT(temperature)
      , n_species(species_count)
      , table(std::move(coefficients))
  {
    if (table.size() != n_species * n_species)
      throw std::invalid_argument("PairDpd: coefficient table must be n_species^2");
    check_symmetric_table();
  }

  void
  PairDpd::check_symmetric_table() const
  {
    for (std::size_t a = 0; a < n_species; ++a)
      for (std::size_t b = 0; b < n_species; ++b)
        {
          const auto &p = table[a * n_species + b], &q = table[b * n_species + a];
          if (p.a != q.a || p.gamma != q.gamma || p.rc != q.rc)
            throw std::invalid_argument("PairDpd: coefficient table must be symmetric");
        }
  }

  void
  PairDpd::set_particle_weights(std::vector<double> weight_by_particle_id, const Blending blending)
  {
    for (std::size_t id = 0; id < weight_by_particle_id.size(); ++id)
      if (!(weight_by_particle_id[id] >= 0 && weight_by_particle_id[id] <= 1))
        throw std::invalid_argument("pair dpd: the weight of particle " + std::to_string(id) +
                                    " is " + std::to_string(weight_by_particle_id[id]) +
                                    ", outside [0, 1]");
    weight_by_id = std::move(weight_by_particle_id);
    blend        = blending;
  }

  void
  PairDpd::write_state(io::Hdf5File &file, const std::string &group) const
  {
    write_weights(file, group + "particle_weights", weight_by_id);
  }

  void
  PairDpd::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const std::string name = group + "particle_weights";
    // The blending is the run's setting, not state: it stays what the run set.
    set_particle_weights(has_dataset(file, name) ? file.read<double>(name) : std::vector<double>{},
                         blend);
  }

  void
  PairDpd::request_cutoffs(PairCutoffTable &cutoffs) const
  {
    for (std::size_t a = 0; a < n_species; ++a)
      for (std::size_t b = 0; b < n_species; ++b)
        {
          const auto &c = table[a * n_species + b];
          // All-zero coefficients exert no force: such a pair is not listed either.
          if (c.rc > 0 && (c.a != 0 || c.gamma != 0))
            cutoffs.set(a, b, std::max(cutoffs.get(a, b), c.rc));
        }
  }

  void
  PairDpd::pair_force(const DpdCoefficients &c,
                      double                 temperature,
                      double                 time_step,
                      const double           d[3],
                      const double           v[3],
                      double                 xi,
                      double                 f[3])
  {
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    f[0] = f[1] = f[2] = 0;
    if (!(r < c.rc) || r == 0)
      return;
    const double w     = 1 - r / c.rc;
    const double sigma = std::sqrt(2 * c.gamma * temperature);
    const double rv    = (d[0] * v[0] + d[1] * v[1] + d[2] * v[2]) / r;
    const double mag   = c.a * w - c.gamma * w * w * rv + sigma * w * xi / std::sqrt(time_step);
    for (int k = 0; k < 3; ++k)
      f[k] = mag * d[k] / r;
  }

  double
  PairDpd::pair_energy(const DpdCoefficients &c, double r)
  {
    if (!(r < c.rc))
      return 0;
    const double w = 1 - r / c.rc;
    return 0.5 * c.a * c.rc * w * w;
  }

  void
  PairDpd::compute(const ForceContext &context, ForceBuffer &forces)
  {
    if (!context.neighbour_list)
      throw std::logic_error("pair dpd needs a neighbour list");
    apply_simd_target_environment_once();
    const ParticleSystem &system = context.system;
    const std::size_t     n      = system.size();
    const std::size_t     ns     = n_species;

    // Per-pair tables in single precision; sigma already divided by sqrt(dt). The four
    // coefficients every interacting pair needs are one 16-byte record a species pair (a, gamma,
    // sigma/sqrt(dt), 1/rc: the kernel reads them with one load where four gathers would be
    // needed); rc^2 and a rc / 2 are tables of their own.
    constexpr std::size_t record = KernelState::record;
    std::vector<float>    pair_records(record * ns * ns), rc2(ns * ns), half_a_rc(ns * ns);
    const double          inv_sqrt_dt = 1.0 / std::sqrt(context.time_step);
    for (std::size_t p = 0; p < ns * ns; ++p)
      {
        const auto &c = table[p];
        float      *r = pair_records.data() + record * p;
        r[0]          = static_cast<float>(c.a);
        r[1]          = static_cast<float>(c.gamma);
        r[2]          = static_cast<float>(std::sqrt(2 * c.gamma * kBT) * inv_sqrt_dt);
        r[3]          = c.rc > 0 ? static_cast<float>(1 / c.rc) : 0.0f;
        rc2[p]        = static_cast<float>(c.rc * c.rc);
        half_a_rc[p]  = static_cast<float>(0.5 * c.a * c.rc);
      }
    // One coefficient set for all pairs of the species present: the kernel then needs no table
    // look-ups. Species without particles (a probe not yet placed, a scene's spare species) do not
    // count, so declaring them costs nothing.
    std::size_t first   = ns;
    bool        uniform = true;
    for (std::size_t a = 0; a < ns; ++a)
      for (std::size_t b = 0; b < ns; ++b)
        {
          if (system.population(static_cast<SpeciesIndex>(a)) == 0 ||
              system.population(static_cast<SpeciesIndex>(b)) == 0)
            continue;
          const auto &c = table[a * ns + b];
          if (first == ns)
            first = a * ns + b;
          const auto &f = table[first];
          uniform       = uniform && c.a == f.a && c.gamma == f.gamma && c.rc == f.rc;
        }
    if (first == ns)
      first = 0;
    if (uniform && first != 0)
      {
        // The uniform kernel reads entry 0 of the tables.
        std::copy_n(pair_records.data() + record * first, record, pair_records.data());
        rc2[0] = rc2[first], half_a_rc[0] = half_a_rc[first];
      }

    const Box        &box = context.box;
    dpd_kernel::Input in{};
    in.n_particles        = n;
    in.row_begin          = context.neighbour_list->row_begins().data();
    in.row_end            = context.neighbour_list->row_ends().data();
    in.neighbours         = context.neighbour_list->neighbours().data();
    const KernelState &ks = context.kernel_state;
    in.positions          = ks.positions.data();
    in.velocities         = ks.velocities.data();
    in.max_row            = context.neighbour_list->max_row();
    in.n_species          = ns;
    in.pair_records       = pair_records.data();
    in.rc2 = rc2.data(), in.half_a_rc = half_a_rc.data();
    in.uniform = uniform;
    for (unsigned int d = 0; d < 3; ++d)
      {
        in.length[d]     = static_cast<float>(box.lengths()[d]);
        in.inv_length[d] = static_cast<float>(box.inverse_periodic_lengths()[d]);
      }
    const bool le  = box.lees_edwards_mode() != LeesEdwardsMode::none;
    in.le_offset   = le ? static_cast<float>(box.image_offset(context.time)) : 0.0f;
    in.le_velocity = le ? static_cast<float>(box.image_velocity(context.time)) : 0.0f;
    in.key         = step_key(context.seed, context.step);
    in.fx = forces.fx.data(), in.fy = forces.fy.data(), in.fz = forces.fz.data();
    in.bin_of  = context.bin_of ? context.bin_of->data() : nullptr;
    in.weights = nullptr;
    if (!weight_by_id.empty())
      {
        // By index for the kernel, from the ids of this step's order (rebuilt every call: the
        // particles are reordered at list builds, and n floats cost little beside the pairs).
        weight_by_index.resize(n);
        for (std::size_t i = 0; i < n; ++i)
          {
            const std::uint32_t id = system.id[i];
            weight_by_index[i] =
                id < weight_by_id.size() ? static_cast<float>(weight_by_id[id]) : 1.0f;
          }
        in.weights                = weight_by_index.data();
        in.conservative_by_member = blend == Blending::force;
      }

    const std::size_t     n_bins   = context.tallies ? context.tallies->size() : 0;
    constexpr std::size_t block    = 256;
    const std::size_t     n_blocks = (n + block - 1) / block;
    // Each thread takes a contiguous range of blocks, so that forces, positions and velocities
    // stay in its own core's cache (handing blocks to whichever thread is free balances unequal
    // cores but costs more in cache traffic: measured 10.9 M against 13.0-13.9 M particle-steps/s
    // on two threads). The ranges start as equal shares of the particles, as the integrator's,
    // and then follow the threads' measured speed: the two cores of a shared virtual machine can
    // differ by a third, and with fixed shares the faster one waits. Moving the boundary by a few
    // blocks costs little cache traffic. Each particle's force is written by exactly one thread and
    // fixed-point sums make it independent of who computed what; the virial and energy are tallied
    // per block and summed in block order, so they too are the same for any thread count and split.
    std::vector<VirialTally> block_tallies(context.tallies ? n_blocks * n_bins : 0);
    const int                n_threads = std::min<int>(omp_get_max_threads(), n_blocks);
    if (thread_share.size() != static_cast<std::size_t>(std::max(n_threads, 1)))
      thread_share.assign(std::max(n_threads, 1), 1.0 / std::max(n_threads, 1));
    std::vector<std::size_t> first_block(thread_share.size() + 1, 0);
    double                   cumulative = 0;
    for (std::size_t t = 0; t < thread_share.size(); ++t)
      {
        cumulative += thread_share[t];
        first_block[t + 1] =
            std::min(n_blocks, static_cast<std::size_t>(std::llround(cumulative * n_blocks)));
      }
    first_block.back() = n_blocks;
    std::vector<double> seconds(thread_share.size(), 0.0);
#pragma omp parallel num_threads(std::max(n_threads, 1))
    {
      const int    t     = omp_get_thread_num();
      const double start = omp_get_wtime();
      for (std::size_t b = first_block[t]; b < first_block[t + 1]; ++b)
        {
          const std::size_t begin = b * block, end = std::min(n, begin + block);
          VirialTally      *tally = context.tallies ? block_tallies.data() + b * n_bins : nullptr;
          dpd_kernel::compute(in, begin, end, tally);
        }
      seconds[t] = omp_get_wtime() - start;
    }
    if (n_threads > 1)
      {
        // New shares proportional to each thread's blocks per second, blended with the old ones
        // so that one noisy step does not swing the split.
        std::vector<double> rate(thread_share.size());
        double              total = 0;
        for (std::size_t t = 0; t < rate.size(); ++t)
          {
            const double blocks = static_cast<double>(first_block[t + 1] - first_block[t]);
            rate[t]             = seconds[t] > 0 && blocks > 0 ? blocks / seconds[t] : 0;
            total += rate[t];
          }
        if (total > 0 && std::all_of(rate.begin(), rate.end(), [](double r) { return r > 0; }))
          {
            // Every thread keeps a floor of a quarter of an equal share, so that it always has
            // blocks to be timed on (a thread without blocks would never get any back).
            const double floor = 0.25 / static_cast<double>(rate.size());
            double       sum   = 0;
            for (std::size_t t = 0; t < rate.size(); ++t)
              {
                thread_share[t] = std::max(floor, 0.8 * thread_share[t] + 0.2 * rate[t] / total);
                sum += thread_share[t];
              }
            for (double &share : thread_share)
              share /= sum;
          }
      }
    if (context.tallies)
      for (std::size_t b = 0; b < n_blocks; ++b)
        for (std::size_t k = 0; k < n_bins; ++k)
          (*context.tallies)[k] += block_tallies[b * n_bins + k];
  }
} // namespace cellmech::particles
