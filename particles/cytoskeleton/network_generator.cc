#include "particles/cytoskeleton/network_generator.h"

#include "particles/forces/langevin_thermostat.h"

#include <deal.II/base/parameter_handler.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cellmech::particles::cytoskeleton
{
  using Vec = Eigen::Vector3d;

  void
  NetworkParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    prm.declare_entry("Actin number", "2698", Integer(3), "[count] N_a: filament beads in total.");
    prm.declare_entry("ACP number", "1000", Integer(0), "[count] N_A: ACP particles.");
    prm.declare_entry(
        "Min beads per filament", "3", Integer(2), "[count] Smallest N_af (paper: 3).");
    prm.declare_entry(
        "Max beads per filament", "11", Integer(2), "[count] Largest N_af (paper: 11).");
    prm.declare_entry("Bead spacing",
                      "0.25",
                      Double(0.0),
                      "[length] Filament bond rest length; L_f = (N_af - 1) x spacing.");
    prm.declare_entry("Filament separation",
                      "0.25",
                      Double(0.0),
                      "[length] Closest approach of two filaments at generation "
                      "(non-intersecting filaments).");
    prm.declare_entry(
        "Cross-link reach",
        "1.2",
        Double(0.0),
        "[length] Largest bead-bead distance one ACP bridges in the polymerization. An ACP "
        "bond built longer than the ACP rest length starts at its built length as rest length, "
        "and the relaxation shrinks it, pulling the filaments together.");
    prm.declare_entry("ACP rest length", "0.2", Double(0.0), "[length] ACP bond rest length.");
    prm.declare_entry("ACP rest angle",
                      "90",
                      Double(0.0, 180.0),
                      "[degree] Rest angle filament neighbour - bead - ACP.");
    prm.declare_entry("Seed", "1", Integer(0, 2147483647), "[-] Seed of the generator.");
    prm.declare_entry("Filament spring constant",
                      "8e4",
                      Double(0.0),
                      "[energy/length^2] k_f, U = k_f (r - r0)^2.");
    prm.declare_entry("Filament bending stiffness",
                      "350",
                      Double(0.0),
                      "[energy] k_fbend, U = k (theta - pi)^2.");
    prm.declare_entry(
        "ACP spring constant", "8e3", Double(0.0), "[energy/length^2] k_A, U = k_A (r - r0)^2.");
    prm.declare_entry("ACP-filament bending stiffness",
                      "550",
                      Double(0.0),
                      "[energy] k_f-A, U = k (theta - theta0)^2.");
    prm.declare_entry("ACP-filament torsion stiffness",
                      "470",
                      Double(0.0),
                      "[energy] k_t of eq 8, U = k_t [1 - cos(phi - phi0)].");
  }

  void
  NetworkParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    n_beads         = static_cast<unsigned int>(prm.get_integer("Actin number"));
    n_acps          = static_cast<unsigned int>(prm.get_integer("ACP number"));
    min_beads       = static_cast<unsigned int>(prm.get_integer("Min beads per filament"));
    max_beads       = static_cast<unsigned int>(prm.get_integer("Max beads per filament"));
    bead_spacing    = prm.get_double("Bead spacing");
    min_separation  = prm.get_double("Filament separation");
    crosslink_reach = prm.get_double("Cross-link reach");
    acp_rest_length = prm.get_double("ACP rest length");
    acp_angle       = prm.get_double("ACP rest angle") * M_PI / 180.0;
    seed            = static_cast<std::uint32_t>(prm.get_integer("Seed"));
    k_filament      = prm.get_double("Filament spring constant");
    k_bend          = prm.get_double("Filament bending stiffness");
    k_acp           = prm.get_double("ACP spring constant");
    k_acp_bend      = prm.get_double("ACP-filament bending stiffness");
    k_torsion       = prm.get_double("ACP-filament torsion stiffness");
  }

  NetworkDomain
  NetworkDomain::sphere(const Eigen::Vector3d &c, double r)
  {
    NetworkDomain d;
    d.periodic = false;
    d.center   = c;
    d.radius   = r;
    return d;
  }

  NetworkDomain
  NetworkDomain::box(const std::array<double, 3> &l)
  {
    NetworkDomain d;
    d.periodic = true;
    d.lengths  = l;
    return d;
  }

  namespace
  {
    /// Geometry of the domain: minimum image and wrapping in the periodic case.
    struct Geometry
    {
      const NetworkDomain &domain;

      Vec
      difference(const Vec &a, const Vec &b) const
      {
        Vec d = a - b;
        if (domain.periodic)
          for (int k = 0; k < 3; ++k)
            d[k] -= domain.lengths[k] * std::round(d[k] / domain.lengths[k]);
        return d;
      }
      Vec
      wrap(Vec x) const
      {
        if (domain.periodic)
          for (int k = 0; k < 3; ++k)
            x[k] -= domain.lengths[k] * std::floor(x[k] / domain.lengths[k]);
        return x;
      }
      bool
      inside(const Vec &x) const
      {
        return domain.periodic || (x - domain.center).norm() <= domain.radius;
      }
    };

    /// Uniform cell grid over the domain for short-range searches (cells no smaller than `reach`).
    class Grid
    {
    public:
      Grid(const NetworkDomain &domain, double reach)
          : periodic(domain.periodic)
      {
        for (int k = 0; k < 3; ++k)
          {
            const double extent = periodic ? domain.lengths[k] : 2 * domain.radius + 2 * reach;
            origin[k]           = periodic ? 0.0 : domain.center[k] - domain.radius - reach;
            n[k]                = std::max(1, static_cast<int>(std::floor(extent / reach)));
            if (periodic && n[k] < 3)
              n[k] = 1; // one cell: every point is a neighbour candidate, visited once
            size[k] = extent / n[k];
          }
        cells.resize(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
      }

      void
      insert(const Vec &x, std::uint32_t item)
      {
        cells[cell_of(x)].push_back(item);
      }

      /// Call f(item) for every item in the 27 cells around x (each cell once).
      template <typename F>
      void
      visit(const Vec &x, F f) const
      {
        int c[3];
        coordinates(x, c);
        int lo[3], hi[3];
        for (int k = 0; k < 3; ++k)
          {
            lo[k] = n[k] >= 3 || !periodic ? c[k] - 1 : 0;
            hi[k] = n[k] >= 3 || !periodic ? c[k] + 1 : n[k] - 1;
          }
        for (int i = lo[0]; i <= hi[0]; ++i)
          for (int j = lo[1]; j <= hi[1]; ++j)
            for (int k = lo[2]; k <= hi[2]; ++k)
              {
                int  q[3] = {i, j, k};
                bool skip = false;
                for (int d = 0; d < 3; ++d)
                  {
                    if (periodic)
                      q[d] = (q[d] % n[d] + n[d]) % n[d];
                    else if (q[d] < 0 || q[d] >= n[d])
                      skip = true;
                  }
                if (skip)
                  continue;
                for (const auto item :
                     cells[(static_cast<std::size_t>(q[0]) * n[1] + q[1]) * n[2] + q[2]])
                  f(item);
              }
      }

    private:
      void
      coordinates(const Vec &x, int c[3]) const
      {
        for (int k = 0; k < 3; ++k)
          {
            double u = (x[k] - origin[k]) / size[k];
            if (periodic)
              u -= n[k] * std::floor(u / n[k]);
            c[k] = std::clamp(static_cast<int>(std::floor(u)), 0, n[k] - 1);
          }
      }
      std::size_t
      cell_of(const Vec &x) const
      {
        int c[3];
        coordinates(x, c);
        return (static_cast<std::size_t>(c[0]) * n[1] + c[1]) * n[2] + c[2];
      }

      bool                                    periodic;
      int                                     n[3];
      double                                  origin[3], size[3];
      std::vector<std::vector<std::uint32_t>> cells;
    };

    Vec
    random_unit(std::mt19937_64 &rng)
    {
      std::normal_distribution<double> g(0.0, 1.0);
      Vec                              e;
      do
        e = Vec(g(rng), g(rng), g(rng));
      while (e.norm() < 1e-6);
      return e.normalized();
    }

    Vec
    random_point(const NetworkDomain &domain, std::mt19937_64 &rng)
    {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      if (domain.periodic)
        return Vec(
            u(rng) * domain.lengths[0], u(rng) * domain.lengths[1], u(rng) * domain.lengths[2]);
      Vec x;
      do
        x = Vec(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
      while (x.squaredNorm() > 1);
      return domain.center + domain.radius * x;
    }

    double
    dihedral(const Geometry &g, const Vec &p0, const Vec &p1, const Vec &p2, const Vec &p3)
    {
      const Vec a = g.difference(p1, p0), b = g.difference(p2, p1), c = g.difference(p3, p2);
      return DihedralTorsion::dihedral_angle(a.data(), b.data(), c.data());
    }
  } // namespace

  Network
  generate_network(ParticleSystem          &system,
                   SpeciesIndex             actin,
                   SpeciesIndex             acp,
                   const NetworkParameters &p,
                   const NetworkDomain     &domain)
  {
    if (p.min_beads < 2 || p.max_beads < p.min_beads || p.n_beads < p.min_beads)
      throw std::invalid_argument("network: need 2 <= min beads <= max beads <= actin number");
    const Geometry  geometry{domain};
    std::mt19937_64 rng(0x9E3779B97F4A7C15ull ^ p.seed);

    // 1. Filaments, rejecting any that comes closer than min_separation to one already placed.
    // Each filament is tested by sample points every spacing/4 along it.
    const double                       sample_step = p.bead_spacing / 4;
    Grid                               samples(domain, std::max(p.min_separation, 1e-3));
    std::vector<Vec>                   sample_x;
    std::vector<std::uint32_t>         sample_filament;
    std::vector<std::vector<Vec>>      filament_x;
    std::uniform_int_distribution<int> n_draw(static_cast<int>(p.min_beads),
                                              static_cast<int>(p.max_beads));
    unsigned long                      attempts  = 0;
    unsigned int                       remaining = p.n_beads;
    while (remaining > 0)
      {
        unsigned int n = static_cast<unsigned int>(n_draw(rng));
        if (n > remaining || remaining - n < p.min_beads)
          n = remaining <= p.max_beads ? remaining : remaining - p.min_beads;
        const auto filament = static_cast<std::uint32_t>(filament_x.size());
        for (;;)
          {
            if (++attempts > p.max_attempts)
              throw std::runtime_error(
                  "network: could not place " + std::to_string(remaining) + " more beads after " +
                  std::to_string(p.max_attempts) + " attempts (" +
                  std::to_string(filament_x.size()) +
                  " filaments placed): the domain is too small for the filament separation");
            const Vec        start = random_point(domain, rng);
            const Vec        e     = random_unit(rng);
            std::vector<Vec> x(n);
            bool             ok = true;
            for (unsigned int k = 0; k < n && ok; ++k)
              {
                x[k] = start + (k * p.bead_spacing) * e;
                ok   = geometry.inside(x[k]);
              }
            if (!ok)
              continue;
            std::vector<Vec> s;
            const auto       n_samples =
                static_cast<int>(std::lround((n - 1) * p.bead_spacing / sample_step));
            for (int m = 0; m <= n_samples && ok; ++m)
              {
                const Vec y = geometry.wrap(start + (m * sample_step) * e);
                samples.visit(y, [&](std::uint32_t q) {
                  if (ok && geometry.difference(y, sample_x[q]).norm() < p.min_separation)
                    ok = false;
                });
                s.push_back(y);
              }
            if (!ok)
              continue;
            for (const auto &y : s)
              {
                samples.insert(y, static_cast<std::uint32_t>(sample_x.size()));
                sample_x.push_back(y);
                sample_filament.push_back(filament);
              }
            for (auto &y : x)
              y = geometry.wrap(y);
            filament_x.push_back(std::move(x));
            remaining -= n;
            break;
          }
      }

    Network                    net;
    std::vector<Vec>           bead_x;
    std::vector<std::uint32_t> bead_filament;
    for (std::size_t f = 0; f < filament_x.size(); ++f)
      {
        std::vector<std::uint32_t> ids;
        for (const auto &x : filament_x[f])
          {
            ids.push_back(system.add_particle(actin, x[0], x[1], x[2]));
            net.beads.push_back(ids.back());
            bead_x.push_back(x);
            bead_filament.push_back(static_cast<std::uint32_t>(f));
          }
        net.filaments.push_back(std::move(ids));
      }

    // 2. Polymerization: every pair of beads on different filaments within reach is a candidate;
    // a pair whose beads are both free takes the next ACP.
    struct Pair
    {
      double        distance;
      std::uint64_t tie;
      std::uint32_t a, b;
    };
    std::vector<Pair> pairs;
    if (p.bind_at_generation)
      {
        Grid near(domain, std::max(p.crosslink_reach, 1e-3));
        for (std::uint32_t i = 0; i < bead_x.size(); ++i)
          near.insert(bead_x[i], i);
        for (std::uint32_t i = 0; i < bead_x.size(); ++i)
          near.visit(bead_x[i], [&](std::uint32_t j) {
            if (j <= i || bead_filament[j] == bead_filament[i])
              return;
            const double d = geometry.difference(bead_x[i], bead_x[j]).norm();
            if (d <= p.crosslink_reach)
              pairs.push_back({d, 0, i, j});
          });
      }
    // Closest pairs first, as binding at a rate that falls with distance would order them; equal
    // distances in a seeded random order.
    for (auto &pr : pairs)
      pr.tie = rng();
    std::sort(pairs.begin(), pairs.end(), [](const Pair &x, const Pair &y) {
      return x.distance < y.distance || (x.distance == y.distance && x.tie < y.tie);
    });
    std::vector<char>                         bead_taken(bead_x.size(), 0);
    std::vector<std::array<std::uint32_t, 2>> crosslinks; // bead indices
    std::vector<Vec>                          acp_x;
    // Two passes: first at most one cross-link per pair of filaments (links that join the
    // network), then the remaining ACPs on any free pair (links that stiffen it).
    std::set<std::pair<std::uint32_t, std::uint32_t>> linked_filaments;
    for (int pass = 0; pass < 2; ++pass)
      for (const auto &pr : pairs)
        {
          if (acp_x.size() >= p.n_acps)
            break;
          if (bead_taken[pr.a] || bead_taken[pr.b])
            continue;
          const auto fa = bead_filament[pr.a], fb = bead_filament[pr.b];
          if (pass == 0 && !linked_filaments.insert({std::min(fa, fb), std::max(fa, fb)}).second)
            continue;
          bead_taken[pr.a] = bead_taken[pr.b] = 1;
          const Vec    d                      = geometry.difference(bead_x[pr.b], bead_x[pr.a]);
          const double dist                   = d.norm();
          Vec          x                      = bead_x[pr.a] + 0.5 * d;
          if (dist < 2 * p.acp_rest_length)
            {
              // Off the line between the beads, so that both ACP bonds start at their rest
              // length.
              Vec e = random_unit(rng);
              e     = (e - e.dot(d) / (dist * dist) * d);
              if (e.norm() < 1e-6)
                e = d.unitOrthogonal();
              x += std::sqrt(p.acp_rest_length * p.acp_rest_length - 0.25 * dist * dist) *
                   e.normalized();
            }
          acp_x.push_back(geometry.wrap(x));
          crosslinks.push_back({{pr.a, pr.b}});
        }
    const std::size_t n_linked = acp_x.size();
    // ACPs left over when the reachable pairs ran out start free, anywhere in the domain.
    while (acp_x.size() < p.n_acps)
      acp_x.push_back(random_point(domain, rng));
    for (std::size_t a = 0; a < acp_x.size(); ++a)
      {
        net.acps.push_back(system.add_particle(acp, acp_x[a][0], acp_x[a][1], acp_x[a][2]));
        if (a < n_linked)
          for (const auto b : crosslinks[a])
            {
              net.acp_bonds.push_back({{net.acps.back(), net.beads[b]}});
              net.acp_bond_rest.push_back(
                  std::max(p.acp_rest_length, geometry.difference(acp_x[a], bead_x[b]).norm()));
            }
      }

    net.map.resize(system.size());
    for (std::size_t f = 0; f < net.filaments.size(); ++f)
      {
        const auto &ids = net.filaments[f];
        for (std::size_t k = 0; k < ids.size(); ++k)
          {
            net.map.filament_of[ids[k]] = static_cast<std::uint32_t>(f);
            if (k > 0)
              net.map.previous[ids[k]] = ids[k - 1];
            if (k + 1 < ids.size())
              net.map.next[ids[k]] = ids[k + 1];
          }
      }

    // 3. Dihedral constraints of every cross-link, at the twist the network was built with.
    std::vector<Vec> x_of(system.size());
    for (std::size_t b = 0; b < net.beads.size(); ++b)
      x_of[net.beads[b]] = bead_x[b];
    for (std::size_t a = 0; a < n_linked; ++a)
      {
        const std::uint32_t b1 = net.beads[crosslinks[a][0]], b2 = net.beads[crosslinks[a][1]];
        const std::uint32_t n1 = net.map.torsion_neighbour(b1), n2 = net.map.torsion_neighbour(b2);
        net.torsions.push_back({{n1, b1, b2, n2}});
        net.torsion_rest.push_back(dihedral(geometry, x_of[n1], x_of[b1], x_of[b2], x_of[n2]));
      }
    return net;
  }

  Connectivity
  connectivity(const Network &net, const std::vector<std::array<std::uint32_t, 2>> &acp_bonds)
  {
    Connectivity               c;
    const std::size_t          nf = net.filaments.size();
    std::vector<std::uint32_t> parent(nf);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t f) {
      while (parent[f] != f)
        f = parent[f] = parent[parent[f]];
      return f;
    };
    std::vector<std::vector<std::uint32_t>> held(net.map.filament_of.size());
    for (const auto &[acp_id, bead] : acp_bonds)
      held[acp_id].push_back(bead);
    for (const auto a : net.acps)
      {
        const auto &h = held[a];
        if (h.empty())
          ++c.n_free_acps;
        else if (h.size() == 1)
          ++c.n_dangling;
        else
          {
            ++c.n_crosslinks;
            const auto r1 = find(net.map.filament_of[h[0]]), r2 = find(net.map.filament_of[h[1]]);
            if (r1 != r2)
              parent[r1] = r2;
          }
      }
    std::vector<std::size_t> beads_in(nf, 0), filaments_in(nf, 0);
    for (std::uint32_t f = 0; f < nf; ++f)
      {
        beads_in[find(f)] += net.filaments[f].size();
        ++filaments_in[find(f)];
      }
    const auto biggest      = std::max_element(beads_in.begin(), beads_in.end()) - beads_in.begin();
    c.n_filaments           = nf;
    c.largest_cluster_beads = beads_in[biggest];
    c.largest_cluster_filaments = filaments_in[biggest];
    c.largest_cluster_fraction  = static_cast<double>(beads_in[biggest]) / net.beads.size();
    c.crosslinks_per_filament   = nf ? 2.0 * c.n_crosslinks / nf : 0.0;
    return c;
  }

  NetworkTerms
  make_network_terms(const Network &net, const NetworkParameters &p, double max_bond_length)
  {
    NetworkTerms t;
    t.filament_bonds =
        std::make_unique<BondHarmonic>("filament bonds", p.k_filament, max_bond_length);
    t.acp_bonds       = std::make_unique<BondHarmonic>("acp bonds", p.k_acp, max_bond_length);
    t.filament_angles = std::make_unique<AngleHarmonic>("filament angles", p.k_bend);
    t.acp_angles      = std::make_unique<AngleHarmonic>("acp angles", p.k_acp_bend);
    t.torsion         = std::make_unique<DihedralTorsion>("acp torsion", p.k_torsion);
    for (const auto &ids : net.filaments)
      {
        for (std::size_t k = 0; k + 1 < ids.size(); ++k)
          t.filament_bonds->add_bond(ids[k], ids[k + 1], p.bead_spacing);
        for (std::size_t k = 0; k + 2 < ids.size(); ++k)
          t.filament_angles->add_angle(ids[k], ids[k + 1], ids[k + 2], M_PI);
      }
    for (std::size_t k = 0; k < net.acp_bonds.size(); ++k)
      {
        const auto [acp_id, bead] = net.acp_bonds[k];
        t.acp_bonds->add_bond(acp_id, bead, net.acp_bond_rest[k]);
        for (const auto n : {net.map.previous[bead], net.map.next[bead]})
          if (n != no_particle)
            t.acp_angles->add_angle(n, bead, acp_id, p.acp_angle);
      }
    for (std::size_t k = 0; k < net.torsions.size(); ++k)
      t.torsion->add_dihedral(net.torsions[k], net.torsion_rest[k]);
    return t;
  }

  std::size_t
  add_crosslink_torsions(const ParticleSystem                            &system,
                         const Box                                       &box,
                         double                                           time,
                         const Network                                   &net,
                         const std::vector<std::array<std::uint32_t, 2>> &acp_bonds,
                         DihedralTorsion                                 &term)
  {
    std::vector<std::vector<std::uint32_t>> held(net.map.filament_of.size());
    for (const auto &[acp_id, bead] : acp_bonds)
      held[acp_id].push_back(bead);
    std::size_t added = 0;
    for (const auto a : net.acps)
      {
        const auto &h = held[a];
        if (h.size() != 2)
          continue;
        const std::array<std::uint32_t, 4> ids = {
            {net.map.torsion_neighbour(h[0]), h[0], h[1], net.map.torsion_neighbour(h[1])}};
        if (ids[0] == no_particle || ids[3] == no_particle)
          continue;
        term.add_dihedral(ids, DihedralTorsion::current_angle(system, box, time, ids));
        ++added;
      }
    return added;
  }

  Network
  assemble_in_cell(ParticleSystem          &system,
                   SpeciesIndex             actin,
                   SpeciesIndex             acp,
                   const NetworkParameters &parameters,
                   const Eigen::Vector3d   &center,
                   double                   radius,
                   double                   margin)
  {
    if (!(radius > margin))
      throw std::invalid_argument("network: the cell radius must exceed the margin");
    return generate_network(
        system, actin, acp, parameters, NetworkDomain::sphere(center, radius - margin));
  }

  std::vector<std::array<std::uint32_t, 2>>
  link_to_membrane(const ParticleSystem             &system,
                   const Network                    &net,
                   const std::vector<std::uint32_t> &membrane_ids,
                   double                            reach)
  {
    std::vector<char>                         taken(net.beads.size(), 0);
    std::vector<std::array<std::uint32_t, 2>> links;
    for (const auto m : membrane_ids)
      {
        const auto  i = system.index(m);
        const Vec   xm(system.x[i], system.y[i], system.z[i]);
        double      best = reach;
        std::size_t pick = net.beads.size();
        for (std::size_t b = 0; b < net.beads.size(); ++b)
          {
            if (taken[b])
              continue;
            const auto   j = system.index(net.beads[b]);
            const double d = (Vec(system.x[j], system.y[j], system.z[j]) - xm).norm();
            if (d < best)
              best = d, pick = b;
          }
        if (pick < net.beads.size())
          {
            taken[pick] = 1;
            links.push_back({{m, net.beads[pick]}});
          }
      }
    return links;
  }

  void
  PolymerizationParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    prm.declare_entry("Binding rate k0",
                      "100",
                      Double(0.0),
                      "[1/time] k0_on of the Bell-Dembo binding during the phase, ACCELERATED: "
                      "Table 1's 26e-4 would need ~1e6 steps to assemble the network; the run "
                      "after the phase uses Kinetics/Binding rate k0. The unbinding, the switch "
                      "strengths and the capacities are those of Kinetics.");
    prm.declare_entry("Binding distance",
                      "0.25",
                      Double(0.0),
                      "[length] d_on during the phase: a free ACP slot binds a free bead closer "
                      "than this (at most the actin-acp pair cutoff, Table 2: 0.25).");
    LangevinThermostat::Parameters::declare_parameters(
        prm,
        "1",
        "on the beads and ACPs during the phase only (implicit solvent): the DPD pair "
        "thermostat alone (Table 2 cutoff 0.25) leaves the network generated at rest cold and "
        "nothing diffuses. A free ACP diffuses with D = kBT / zeta.");
    prm.declare_entry("One cross-link per filament pair",
                      "false",
                      dealii::Patterns::Bool(),
                      "During the phase, no ACP may cross-link two filaments that another ACP "
                      "links already (an assembly rule, not the kinetics of eqs 9-10: the ACPs "
                      "then join filaments instead of doubling links within bundles; the static "
                      "polymerization's first pass uses the same rule). Off after the phase.");
    prm.declare_entry("Max steps",
                      "300000",
                      Integer(1),
                      "[steps] Step limit of the phase; reaching it is reported as the target "
                      "not reached.");
    prm.declare_entry("Target cluster fraction",
                      "0.9",
                      Double(0.0, 1.0),
                      "[-] The phase ends when the largest cross-linked cluster holds this "
                      "fraction of the beads.");
    prm.declare_entry("Check interval",
                      "1000",
                      Integer(1),
                      "[steps] How often the connectivity is measured (and written to "
                      "polymerization.csv).");
    prm.declare_entry("Plateau checks",
                      "20",
                      Integer(0),
                      "[checks] The phase ends as plateaued when the cross-link count grew by at "
                      "most Plateau growth x the count over this many checks (0: never).");
    prm.declare_entry("Plateau growth",
                      "0.01",
                      Double(0.0),
                      "[-] Relative growth of the cross-link count below which it has "
                      "plateaued.");
  }

  void
  PolymerizationParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    k0_on = prm.get_double("Binding rate k0");
    d_on  = prm.get_double("Binding distance");
    LangevinThermostat::Parameters thermostat;
    thermostat.parse_parameters(prm);
    friction                        = thermostat.friction;
    one_crosslink_per_filament_pair = prm.get_bool("One cross-link per filament pair");
    max_steps                       = static_cast<std::uint64_t>(prm.get_integer("Max steps"));
    target_fraction                 = prm.get_double("Target cluster fraction");
    check_interval                  = static_cast<unsigned int>(prm.get_integer("Check interval"));
    plateau_checks                  = static_cast<unsigned int>(prm.get_integer("Plateau checks"));
    plateau_growth                  = prm.get_double("Plateau growth");
  }

  BellDemboParameters
  PolymerizationParameters::binding(const BellDemboParameters &model) const
  {
    BellDemboParameters b             = model;
    b.k0_on                           = k0_on;
    b.d_on                            = d_on;
    b.one_crosslink_per_filament_pair = one_crosslink_per_filament_pair;
    return b;
  }

  std::string
  to_string(PolymerizationEnd end)
  {
    switch (end)
      {
        case PolymerizationEnd::target:
          return "target";
        case PolymerizationEnd::plateau:
          return "plateau";
        case PolymerizationEnd::step_limit:
          break;
      }
    return "step limit";
  }

  PolymerizationResult
  diffusive_polymerization(Engine                                        &engine,
                           const Network                                 &net,
                           const BondHarmonic                            &acp_bonds,
                           const PolymerizationParameters                &p,
                           LangevinThermostat                            *thermostat,
                           const std::function<void(std::uint64_t step)> &progress,
                           std::uint64_t                                  first_step)
  {
    if (p.check_interval == 0)
      throw std::invalid_argument("polymerization: the check interval must be positive");
    if (p.friction > 0 && !thermostat)
      throw std::invalid_argument("polymerization: a friction needs a Langevin thermostat term");
    if (thermostat)
      thermostat->set_friction(p.friction);
    const ParticleSystem &s      = engine.system();
    auto                  sample = [&](std::uint64_t step) {
      PolymerizationSample q;
      q.step               = step;
      q.time               = s.time;
      q.connectivity       = connectivity(net, acp_bonds.bonds().all_ids());
      double twice_kinetic = 0;
      for (std::size_t i = 0; i < s.size(); ++i)
        twice_kinetic +=
            (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]) / s.inverse_mass(i);
      q.temperature = s.size() ? twice_kinetic / (3.0 * static_cast<double>(s.size())) : 0.0;
      return q;
    };
    PolymerizationResult r;
    r.history.push_back(sample(first_step));
    std::uint64_t step = first_step;
    auto          done = [&]() {
      const PolymerizationSample &now = r.history.back();
      std::ostringstream          why;
      if (now.connectivity.largest_cluster_fraction >= p.target_fraction)
        {
          why << "largest cluster fraction " << now.connectivity.largest_cluster_fraction
              << " >= target " << p.target_fraction << " at step " << now.step;
          r.end       = PolymerizationEnd::target;
          r.criterion = why.str();
          return true;
        }
      const std::size_t n = r.history.size();
      if (p.plateau_checks > 0 && n > p.plateau_checks && now.connectivity.n_crosslinks > 0)
        {
          const PolymerizationSample &then = r.history[n - 1 - p.plateau_checks];
          const double                grown = static_cast<double>(now.connectivity.n_crosslinks) -
                               static_cast<double>(then.connectivity.n_crosslinks);
          if (grown <= p.plateau_growth * static_cast<double>(now.connectivity.n_crosslinks))
            {
              why << "cross-links plateaued: " << then.connectivity.n_crosslinks << " at step "
                  << then.step << ", " << now.connectivity.n_crosslinks << " at step " << now.step
                  << " (growth <= " << p.plateau_growth << " x the count over " << p.plateau_checks
                  << " checks); largest cluster fraction "
                  << now.connectivity.largest_cluster_fraction << " < target " << p.target_fraction;
              r.end       = PolymerizationEnd::plateau;
              r.criterion = why.str();
              return true;
            }
        }
      return false;
    };
    if (!done())
      {
        while (step < p.max_steps)
          {
            engine.step();
            ++step;
            if (progress)
              progress(step);
            if (step % p.check_interval == 0 || step == p.max_steps)
              {
                r.history.push_back(sample(step));
                if (done())
                  break;
              }
          }
        if (step >= p.max_steps && r.criterion.empty())
          {
            std::ostringstream why;
            why << "step limit " << p.max_steps << " reached: largest cluster fraction "
                << r.history.back().connectivity.largest_cluster_fraction << " < target "
                << p.target_fraction << " (NOT reached)";
            r.end       = PolymerizationEnd::step_limit;
            r.criterion = why.str();
          }
      }
    if (thermostat)
      thermostat->set_friction(0);
    r.steps = step;
    r.final = r.history.back().connectivity;
    return r;
  }

  BellDemboParameters
  membrane_link_parameters()
  {
    BellDemboParameters p;
    p.sigma_on           = 1e-4;
    p.sigma_off          = 1e-4;
    p.ligand_capacity    = 1;
    p.receptor_capacity  = 1;
    p.distinct_filaments = false;
    return p;
  }
} // namespace cellmech::particles::cytoskeleton
