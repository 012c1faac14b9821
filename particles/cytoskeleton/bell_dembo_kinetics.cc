#include "particles/cytoskeleton/bell_dembo_kinetics.h"

#include "particles/core/parameter_error.h"
#include "particles/core/random.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace cellmech::particles::cytoskeleton
{
  void
  BellDemboParameters::declare_parameters(dealii::ParameterHandler &prm, bool cell)
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    prm.declare_entry(
        "Binding rate k0", "26e-4", Double(0.0), "[1/time] Binding rate at l = l0 (Table 1 k^0).");
    prm.declare_entry("Unbinding rate k0",
                      "26e-4",
                      Double(0.0),
                      "[1/time] Zero-force unbinding rate at l = l0 (Table 1 k^0).");
    prm.declare_entry(
        "Binding switch strength",
        cell ? "1e-4" : "3.5e-4",
        Double(),
        "[energy/length^2] sigma_on of eq 9 (Table 1: 3.5e-4 cytoskeleton, 1e-4 cell).");
    prm.declare_entry("Unbinding switch strength",
                      cell ? "1e-4" : "3.5e-4",
                      Double(),
                      "[energy/length^2] sigma_off of eq 9; a negative value makes the unbinding "
                      "rate grow with stretch (a slip bond).");
    prm.declare_entry("Reference distance",
                      "0.2",
                      Double(0.0),
                      "[length] l0 of eq 9: the distance at which the rates equal k0.");
    prm.declare_entry("Binding distance",
                      "0.25",
                      Double(0.0),
                      "[length] d_on: a free ligand binds a free receptor closer than this.");
    prm.declare_entry("Unbinding distance",
                      "0.25",
                      Double(0.0),
                      "[length] d_off: a bond longer than this can break.");
    prm.declare_entry("Bond rest length",
                      "0.2",
                      Double(0.0),
                      "[length] Rest length of a new ligand-receptor bond.");
    prm.declare_entry("Ligand capacity",
                      cell ? "1" : "2",
                      Integer(1, 8),
                      "[count] Receptors one ligand can hold (2 for an ACP).");
    prm.declare_entry("Rest angle",
                      "90",
                      Double(0.0, 180.0),
                      "[degree] Rest angle filament neighbour - bead - ligand of the ligand-"
                      "filament bending term.");
  }

  void
  BellDemboParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    k0_on           = prm.get_double("Binding rate k0");
    k0_off          = prm.get_double("Unbinding rate k0");
    sigma_on        = prm.get_double("Binding switch strength");
    sigma_off       = prm.get_double("Unbinding switch strength");
    l0              = prm.get_double("Reference distance");
    d_on            = prm.get_double("Binding distance");
    d_off           = prm.get_double("Unbinding distance");
    rest_length     = prm.get_double("Bond rest length");
    ligand_capacity = static_cast<unsigned int>(prm.get_integer("Ligand capacity"));
    ligand_angle    = prm.get_double("Rest angle") * M_PI / 180.0;
  }

  double
  BellDemboParameters::binding_rate(double l) const
  {
    return k0_on * std::exp(-sigma_on * (l - l0) * (l - l0) / (2 * kBT));
  }

  double
  BellDemboParameters::unbinding_rate(double l) const
  {
    return k0_off * std::exp(-sigma_off * (l - l0) * (l - l0) / (2 * kBT));
  }

  BellDemboKinetics::BellDemboKinetics(std::string                name,
                                       const BellDemboParameters &parameters,
                                       std::vector<std::uint32_t> ligand_ids,
                                       std::vector<std::uint32_t> receptor_ids,
                                       const FilamentMap         &filament_map,
                                       BondHarmonic              &bond_term,
                                       AngleHarmonic             *angle_term,
                                       DihedralTorsion           *torsion_term)
      : hook_name(std::move(name))
      , params(parameters)
      , ligands(std::move(ligand_ids))
      , receptors(std::move(receptor_ids))
      , filaments(filament_map)
      , bonds(bond_term)
      , angles(angle_term)
      , torsion(torsion_term)
  {
    std::uint32_t max_id = 0;
    for (const auto id : ligands)
      max_id = std::max(max_id, id);
    for (const auto id : receptors)
      max_id = std::max(max_id, id);
    role.assign(std::size_t(max_id) + 1, 0);
    for (const auto id : ligands)
      role[id] = 1;
    for (const auto id : receptors)
      {
        if (role[id] == 1)
          throw std::invalid_argument(hook_name + ": particle " + std::to_string(id) +
                                      " is both ligand and receptor");
        role[id] = 2;
      }
    occupancy.assign(role.size(), 0);
    first_bound.assign(role.size(), no_particle);
    if (params.distinct_filaments || torsion || angles)
      for (const auto id : receptors)
        if (!filaments.is_bead(id))
          throw std::invalid_argument(hook_name + ": receptor " + std::to_string(id) +
                                      " is not a filament bead");
  }

  void
  BellDemboKinetics::count_occupancy()
  {
    std::fill(occupancy.begin(), occupancy.end(), 0);
    std::fill(first_bound.begin(), first_bound.end(), no_particle);
    for (std::size_t b = 0; b < bonds.bonds().size(); ++b)
      {
        const auto [ligand, receptor] = bonds.bonds().ids(b);
        ++occupancy[ligand];
        ++occupancy[receptor];
        if (first_bound[ligand] == no_particle)
          first_bound[ligand] = receptor;
      }
  }

  void
  BellDemboKinetics::setup(PluginContext &context)
  {
    if (role.size() > context.system.size())
      throw std::invalid_argument(hook_name + ": ligand or receptor id beyond the system");
    if (context.neighbour_list)
      {
        const auto &cut = context.neighbour_list->cutoffs();
        for (const auto l : ligands)
          for (const auto r : receptors)
            {
              const auto sl = context.system.species[context.system.index(l)];
              const auto sr = context.system.species[context.system.index(r)];
              if (cut.get(sl, sr) < params.d_on)
                throw ParameterError(
                    hook_name + "/Binding distance",
                    "d_on = " + std::to_string(params.d_on) + " exceeds the pair cutoff " +
                        std::to_string(cut.get(sl, sr)) + " of species " +
                        context.system.species_table().name(sl) + "-" +
                        context.system.species_table().name(sr) + ": candidates would be missed");
              break; // one receptor per ligand species is enough: species are few
            }
      }
    // The bond term is the kinetics' own: a bond it holds between other particles would be
    // counted outside the occupancy tables.
    for (std::size_t b = 0; b < bonds.bonds().size(); ++b)
      {
        const auto [ligand, receptor] = bonds.bonds().ids(b);
        if (ligand >= role.size() || receptor >= role.size() || role[ligand] != 1 ||
            role[receptor] != 2)
          throw std::invalid_argument(hook_name + ": bond " + std::to_string(ligand) + "-" +
                                      std::to_string(receptor) + " of its bond term '" +
                                      bonds.name() + "' is not between a ligand and a receptor");
      }
    count_occupancy();
  }

  void
  BellDemboKinetics::add_torsion(const ParticleSystem &system,
                                 const Box            &box,
                                 double                time,
                                 std::uint32_t         first,
                                 std::uint32_t         second)
  {
    const std::uint32_t n1 = filaments.torsion_neighbour(first);
    const std::uint32_t n2 = filaments.torsion_neighbour(second);
    if (n1 == no_particle || n2 == no_particle)
      return;
    const std::array<std::uint32_t, 4> ids = {{n1, first, second, n2}};
    torsion->add_dihedral(ids, DihedralTorsion::current_angle(system, box, time, ids));
  }

  std::size_t
  BellDemboKinetics::attach_torsion(const ParticleSystem &system,
                                    const Box            &box,
                                    double                time,
                                    DihedralTorsion      &term)
  {
    if (torsion)
      throw std::logic_error(hook_name + ": a torsion term is attached already");
    torsion                  = &term;
    const std::size_t before = term.dihedrals().size();
    const auto       &topo   = bonds.bonds();
    for (std::size_t t = 0; t < topo.size(); ++t)
      {
        const auto ligand = topo.ids(t)[0], receptor = topo.ids(t)[1];
        if (ligand < role.size() && role[ligand] == 1 && first_bound[ligand] != no_particle &&
            first_bound[ligand] != receptor)
          add_torsion(system, box, time, first_bound[ligand], receptor);
      }
    return term.dihedrals().size() - before;
  }

  void
  BellDemboKinetics::bind(const ParticleSystem &system,
                          const Box            &box,
                          double                time,
                          std::uint32_t         ligand,
                          std::uint32_t         receptor)
  {
    bonds.add_bond(ligand, receptor, params.rest_length, system, box);
    if (angles)
      for (const auto n : {filaments.previous[receptor], filaments.next[receptor]})
        if (n != no_particle)
          angles->add_angle(n, receptor, ligand, params.ligand_angle);
    const std::uint32_t first = first_bound[ligand];
    if (torsion && first != no_particle && first != receptor)
      add_torsion(system, box, time, first, receptor);
    ++occupancy[ligand];
    ++occupancy[receptor];
    if (first == no_particle)
      first_bound[ligand] = receptor;
  }

  void
  BellDemboKinetics::end_of_step(PluginContext &context)
  {
    const ParticleSystem &s  = context.system;
    const double          dt = context.time_step;
    count_occupancy();
    auto distance = [&](std::uint32_t ia, std::uint32_t ib) {
      double dx = s.x[ia] - s.x[ib], dy = s.y[ia] - s.y[ib], dz = s.z[ia] - s.z[ib], dv = 0;
      context.box.minimum_image(dx, dy, dz, dv, context.time);
      return std::sqrt(dx * dx + dy * dy + dz * dz);
    }; // Filament pairs cross-linked now (only with the one-link-per-pair rule).
    std::vector<std::uint64_t> linked_pairs;
    auto                       filament_pair = [&](std::uint32_t bead_a, std::uint32_t bead_b) {
      const std::uint64_t fa = filaments.filament_of[bead_a], fb = filaments.filament_of[bead_b];
      return std::min(fa, fb) << 32 | std::max(fa, fb);
    };
    auto already_linked = [&](std::uint32_t first, std::uint32_t rec) {
      return std::binary_search(
          linked_pairs.begin(), linked_pairs.end(), filament_pair(first, rec));
    };
    if (params.one_crosslink_per_filament_pair)
      {
        for (std::size_t b = 0; b < bonds.bonds().size(); ++b)
          {
            const auto [ligand, receptor] = bonds.bonds().ids(b);
            if (first_bound[ligand] != receptor)
              linked_pairs.push_back(filament_pair(first_bound[ligand], receptor));
          }
        std::sort(linked_pairs.begin(), linked_pairs.end());
      }

    // Unbinding draws on the bonds that exist now.
    const std::uint32_t off_key = stream_key(context.seed, context.step, RandomStream::unbinding);
    std::vector<char>   breaks(bonds.bonds().size(), 0);
    for (std::size_t b = 0; b < bonds.bonds().size(); ++b)
      {
        const auto [ligand, receptor] = bonds.bonds().ids(b);
        const double l                = distance(s.index(ligand), s.index(receptor));
        if (!(l > params.d_off))
          continue;
        const double p = 1 - std::exp(-params.unbinding_rate(l) * dt);
        if (uniform_01(pair_random_bits(off_key, ligand, receptor)) < p)
          breaks[b] = 1;
      }

    // Binding draws on the free slots that exist now.
    struct Candidate
    {
      double        u;
      std::uint32_t ligand, receptor;
    };
    std::vector<Candidate> accepted;
    const std::uint32_t    on_key   = stream_key(context.seed, context.step, RandomStream::binding);
    auto                   consider = [&](std::uint32_t i, std::uint32_t j) {
      const std::uint32_t lig = s.id[i], rec = s.id[j];
      if (rec >= role.size() || role[rec] != 2 || occupancy[rec] >= params.receptor_capacity)
        return;
      const std::uint32_t first = first_bound[lig];
      if (first == rec)
        return;
      if (params.distinct_filaments && first != no_particle &&
          filaments.filament_of[first] == filaments.filament_of[rec])
        return;
      if (params.one_crosslink_per_filament_pair && first != no_particle &&
          already_linked(first, rec))
        return;
      const double l = distance(i, j);
      if (!(l < params.d_on))
        return;
      const double p = 1 - std::exp(-params.binding_rate(l) * dt);
      const double u = uniform_01(pair_random_bits(on_key, lig, rec));
      if (u < p)
        accepted.push_back({u, lig, rec});
    };
    const NeighbourList *list = context.neighbour_list;
    for (const auto lig : ligands)
      {
        if (occupancy[lig] >= params.ligand_capacity)
          continue;
        const std::uint32_t i = s.index(lig);
        if (list)
          {
            for (std::uint32_t k = list->row_begins()[i]; k < list->row_ends()[i]; ++k)
              consider(i, list->neighbours()[k]);
          }
        else
          for (const auto rec : receptors)
            consider(i, s.index(rec));
      }
    // Competing draws for one slot: the smallest random number wins (ids break ties).
    std::sort(accepted.begin(), accepted.end(), [](const Candidate &a, const Candidate &b) {
      return std::tie(a.u, a.ligand, a.receptor) < std::tie(b.u, b.ligand, b.receptor);
    });

    // Apply: first the breaks (on the old bond list), then the new bonds.
    std::vector<std::uint32_t> released; // receptors whose bond broke
    for (std::size_t b = 0; b < breaks.size(); ++b)
      if (breaks[b])
        released.push_back(bonds.bonds().ids(b)[1]);
    const std::size_t n_broken =
        bonds.remove_bonds_if([&](std::size_t b) { return breaks[b] != 0; });
    if (n_broken > 0)
      {
        std::sort(released.begin(), released.end());
        auto is_released = [&](std::uint32_t id) {
          return std::binary_search(released.begin(), released.end(), id);
        };
        // A bead holds one ligand of this hook, so every angle centred on a released bead with a
        // ligand at its end, and every torsion about it, belonged to a bond that broke.
        if (angles)
          angles->remove_angles_if([&](std::size_t t) {
            const auto &ids = angles->angles().ids(t);
            return is_released(ids[1]) && ids[2] < role.size() && role[ids[2]] == 1;
          });
        if (torsion)
          torsion->remove_dihedrals_if([&](std::size_t t) {
            const auto &ids = torsion->dihedrals().ids(t);
            return is_released(ids[1]) || is_released(ids[2]);
          });
      }
    count_occupancy();
    // The draws saw the occupancy before the breaks, so a slot freed in this step is not refilled
    // in it; the checks below only keep the capacity rules among this step's successful draws.
    std::size_t n_bound = 0;
    for (const auto &c : accepted)
      {
        if (occupancy[c.ligand] >= params.ligand_capacity ||
            occupancy[c.receptor] >= params.receptor_capacity)
          continue;
        const std::uint32_t first = first_bound[c.ligand];
        if (first == c.receptor)
          continue;
        if (params.distinct_filaments && first != no_particle &&
            filaments.filament_of[first] == filaments.filament_of[c.receptor])
          continue;
        if (params.one_crosslink_per_filament_pair && first != no_particle)
          {
            // Against the pairs linked before this step and those linked earlier in it (the
            // breaks of this step are not subtracted: a pair stays blocked for the step).
            const auto pair = filament_pair(first, c.receptor);
            const auto at   = std::lower_bound(linked_pairs.begin(), linked_pairs.end(), pair);
            if (at != linked_pairs.end() && *at == pair)
              continue;
            linked_pairs.insert(at, pair);
          }
        bind(s, context.box, context.time, c.ligand, c.receptor);
        ++n_bound;
      }
    events.bound_last_step   = n_bound;
    events.unbound_last_step = n_broken;
    events.bound_total += n_bound;
    events.unbound_total += n_broken;
  }

  void
  BellDemboKinetics::set_parameters(const BellDemboParameters &parameters)
  {
    if (parameters.ligand_capacity != params.ligand_capacity ||
        parameters.receptor_capacity != params.receptor_capacity ||
        parameters.distinct_filaments != params.distinct_filaments)
      throw std::invalid_argument(hook_name +
                                  ": the capacity rules cannot change during a run (ligand "
                                  "capacity, receptor capacity, distinct filaments)");
    params = parameters;
  }

  void
  BellDemboKinetics::write_state(io::Hdf5File &file, const std::string &group) const
  {
    file.write(group + "counters",
               std::vector<std::int64_t>{static_cast<std::int64_t>(events.bound_last_step),
                                         static_cast<std::int64_t>(events.unbound_last_step),
                                         static_cast<std::int64_t>(events.bound_total),
                                         static_cast<std::int64_t>(events.unbound_total)});
  }

  void
  BellDemboKinetics::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const auto c = file.read<std::int64_t>(group + "counters");
    if (c.size() != 4)
      throw std::runtime_error(file.path().string() + ": " + group + "counters: 4 values expected");
    events.bound_last_step   = static_cast<std::uint64_t>(c[0]);
    events.unbound_last_step = static_cast<std::uint64_t>(c[1]);
    events.bound_total       = static_cast<std::uint64_t>(c[2]);
    events.unbound_total     = static_cast<std::uint64_t>(c[3]);
  }
} // namespace cellmech::particles::cytoskeleton
