#include "particles/builders/cell_patch.h"

#include "particles/core/parameter_error.h"
#include "particles/io/hdf5_file.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace cellmech::particles
{
  using namespace cytoskeleton;
  using Vec = Eigen::Vector3d;

  void
  CellPatchParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Double;
    prm.enter_subsection("Coupling");
    // "Patch radius" and "Handshake width" of the same subsection belong to the coupling's
    // handshake zone (coupling/handshake_zone.h), which declares them once for both.
    prm.declare_entry("Patch edge length",
                      "0.35",
                      Double(0.0),
                      "[length] Target mean edge of the patch's membrane (at most this; the "
                      "cap is cut from a sphere that fine). The tip needs <= 0.35 on radius 8; "
                      "the whole-cell mesh of 1500 vertices has ~0.79.");
    prm.declare_entry(
        "Rest shape",
        "",
        dealii::Patterns::Anything(),
        "[file] A state of the particles-only run of the same cell after its relaxation "
        "(relaxed_state.h5 of `--set Model=particles`, any membrane resolution; a path "
        "relative to the working directory). The coupled cell then starts in the shape the "
        "particle cell relaxes to instead of the sphere it is built as: the ball's mesh mapped "
        "along rays from the cell centre onto the relaxed membrane, the cap's vertices moved "
        "onto it, the network's particles to their relaxed positions, the volume and area "
        "targets the values it starts with (docs/coupling.md, Rest shape). Empty or sphere: the "
        "sphere as built. auto: the case "
        "makes that state itself, by the scene's particles-only relaxation without noise (Rest "
        "shape steps, friction, vertices), once per cell, kept in Rest shape cache.");
    prm.leave_subsection();
  }

  void
  CellPatchParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Coupling");
    patch_radius    = prm.get_double("Patch radius");
    shell_width     = prm.get_double("Handshake width");
    padding         = prm.get("Blending") == "force" ? prm.get_double("Padding width") : 0.0;
    edge_length     = prm.get_double("Patch edge length");
    rest_shape_file = dealii::Utilities::trim(prm.get("Rest shape"));
    if (rest_shape_file == "sphere")
      rest_shape_file.clear();
    prm.leave_subsection();
    // A file that is not there, or not a state, is bad input before anything runs; whether it
    // holds the scene's cell is known only once the cell is built (build_cell_patch).
    // `auto` is made by the case (cases/common/rest_shape_cache.h), which then names its file.
    if (!rest_shape_file.empty() && rest_shape_file != "auto")
      {
        try
          {
            const io::Hdf5File h5(rest_shape_file, io::Hdf5File::Mode::read);
            for (const char *name : {"x", "y", "z", "species"})
              if (!h5.has(name))
                throw std::runtime_error(rest_shape_file + ": it has no dataset '" + name +
                                         "': not a particle state");
          }
        catch (const std::runtime_error &e) // io::Hdf5Error names the file itself
          {
            throw ParameterError("Coupling/Rest shape", e.what());
          }
      }
  }

  void
  CellPatchParameters::validate(const double radius) const
  {
    if (!(patch_radius > 0))
      throw ParameterError("Coupling/Patch radius", "must be positive");
    if (!(shell_width >= 0))
      throw ParameterError("Coupling/Handshake width", "must not be negative");
    if (!(edge_length > 0))
      throw ParameterError("Coupling/Patch edge length", "must be positive");
    // A region reaching the far side would hold the whole cell: no cap, no continuum part.
    if (!(patch_radius + shell_width + padding < 2 * radius))
      throw ParameterError(
          "Coupling/Patch radius",
          "R_patch + handshake width (+ padding) must be below the cell's diameter " +
              std::to_string(2 * radius));
    // A cap only a few edges across has no interior vertices to speak of.
    if (!(patch_radius + shell_width > 3 * edge_length))
      throw ParameterError("Coupling/Patch edge length",
                           "must be below a third of R_patch + handshake width");
    if (!(centre_direction.norm() > 0))
      throw std::invalid_argument("cell patch: the centre direction must not be zero");
  }

  unsigned int
  sphere_vertices_for_edge(const double radius, const double edge_length)
  {
    // 2V - 4 equilateral triangles of edge l cover the area; the 1 % margin covers the relaxed
    // sphere's mean edge lying ~0.7 % above l (7582 vertices on radius 8: 0.3525 for 0.350).
    const double l    = 0.99 * edge_length;
    const double area = 4 * M_PI * radius * radius;
    const double v    = 2 * area / (std::sqrt(3.0) * l * l) + 2;
    return std::max(12u, static_cast<unsigned int>(std::ceil(v)));
  }

  namespace
  {
    Vec
    position(const ParticleSystem &system, std::uint32_t id)
    {
      const auto i = system.index(id);
      return Vec(system.x[i], system.y[i], system.z[i]);
    }

    /// The part of `whole` (particles in `scratch`) that `keep` selects, created in `system`:
    /// each filament's runs of kept beads become filaments (a lone bead, with no bond to hold it,
    /// is dropped), the kept ACPs stay, and every bond, angle and torsion whose particles all
    /// stay is kept with its rest value.
    /// `placed` gives where a scratch particle starts (its built position, or its relaxed one
    /// with a rest shape): `keep` selects by it; the particles are created where they were built.
    Network
    cut_network(const Network                           &whole,
                const ParticleSystem                    &scratch,
                ParticleSystem                          &system,
                const std::function<bool(const Vec &)>  &keep,
                const std::function<Vec(std::uint32_t)> &placed,
                SpeciesIndex                             actin,
                SpeciesIndex                             acp,
                std::map<std::uint32_t, Vec>            &start)
    {
      Network                    out;
      std::vector<std::uint32_t> new_id(scratch.size(), no_particle);
      std::vector<std::uint32_t> run;
      auto                       flush = [&]() {
        if (run.size() >= 2)
          {
            std::vector<std::uint32_t> ids;
            for (const auto b : run)
              {
                const Vec x = position(scratch, b);
                new_id[b]   = system.add_particle(actin, x[0], x[1], x[2]);
                start[new_id[b]] = placed(b);
                ids.push_back(new_id[b]);
                out.beads.push_back(new_id[b]);
              }
            out.filaments.push_back(std::move(ids));
          }
        run.clear();
      };
      for (const auto &filament : whole.filaments)
        {
          for (const auto b : filament)
            if (keep(placed(b)))
              run.push_back(b);
            else
              flush();
          flush();
        }
      for (const auto a : whole.acps)
        {
          const Vec x = position(scratch, a);
          if (keep(placed(a)))
            {
              new_id[a]        = system.add_particle(acp, x[0], x[1], x[2]);
              start[new_id[a]] = placed(a);
              out.acps.push_back(new_id[a]);
            }
        }
      auto kept = [&](auto ids) {
        for (auto &id : ids)
          if ((id = new_id[id]) == no_particle)
            return std::optional<decltype(ids)>();
        return std::optional<decltype(ids)>(ids);
      };
      for (std::size_t k = 0; k < whole.acp_bonds.size(); ++k)
        if (const auto ids = kept(whole.acp_bonds[k]))
          {
            out.acp_bonds.push_back(*ids);
            out.acp_bond_rest.push_back(whole.acp_bond_rest[k]);
          }
      // A torsion's neighbour beads are those of the whole filament; one cut away drops it.
      for (std::size_t k = 0; k < whole.torsions.size(); ++k)
        if (const auto ids = kept(whole.torsions[k]))
          {
            out.torsions.push_back(*ids);
            out.torsion_rest.push_back(whole.torsion_rest[k]);
          }
      out.map.resize(system.size());
      for (std::size_t f = 0; f < out.filaments.size(); ++f)
        {
          const auto &ids = out.filaments[f];
          for (std::size_t k = 0; k < ids.size(); ++k)
            {
              out.map.filament_of[ids[k]] = static_cast<std::uint32_t>(f);
              if (k > 0)
                out.map.previous[ids[k]] = ids[k - 1];
              if (k + 1 < ids.size())
                out.map.next[ids[k]] = ids[k + 1];
            }
        }
      return out;
    }
  } // namespace

  CellPatch
  build_cell_patch(ParticleSystem            &system,
                   const WholeCellParameters &p,
                   const CellPatchParameters &pp)
  {
    pp.validate(p.radius);
    const auto &species = system.species_table();
    for (const char *name : {"membrane", "actin", "acp"})
      if (!species.contains(name))
        throw std::invalid_argument(std::string("cell patch: the species table lacks '") + name +
                                    "'");
    CellPatch patch;
    const Vec direction = pp.centre_direction.normalized();
    patch.centre        = p.centre + p.radius * direction;
    if (!pp.rest_shape_file.empty())
      {
        try
          {
            patch.rest_shape =
                std::make_shared<const RelaxedCellShape>(pp.rest_shape_file, p, species);
          }
        catch (const std::runtime_error &e)
          {
            throw ParameterError("Coupling/Rest shape", pp.rest_shape_file + ": " + e.what());
          }
        patch.centre = patch.rest_shape->surface_point(direction);
      }
    const RelaxedCellShape *shape = patch.rest_shape.get();
    patch.patch_radius            = pp.patch_radius;
    patch.shell_width             = pp.shell_width;
    patch.padding                 = pp.padding;
    const double outer            = pp.patch_radius + pp.shell_width + pp.padding;
    const auto   keep             = [&](const Vec &x) { return (x - patch.centre).norm() < outer; };

    // The fine sphere is built whole and cut: its relaxed triangles are as even at the cap as
    // anywhere, and the cut's boundary needs no stitching. With a rest shape it is cut where
    // its vertices start, and keeps its built positions until move_to_rest_shape().
    WholeCell   &cell = patch.cell;
    MembraneMesh sphere =
        sphere_mesh(p.radius, sphere_vertices_for_edge(p.radius, pp.edge_length), p.centre);
    const std::vector<Vec> built_positions = sphere.positions;
    if (shape) // each vertex starts on the relaxed membrane, along its ray
      for (auto &x : sphere.positions)
        x = shape->surface_point(x - p.centre);
    std::vector<std::uint32_t> original;
    cell.mesh                       = sphere.cut(keep, &original);
    std::vector<Vec> membrane_start = cell.mesh.positions;
    for (std::size_t k = 0; k < original.size(); ++k)
      cell.mesh.positions[k] = built_positions[original[k]];
    const auto loops = cell.mesh.boundary_loops();
    if (loops.size() != 1 || cell.mesh.euler_characteristic() != 1)
      throw std::runtime_error("cell patch: the membrane cap is not a disc (" +
                               std::to_string(loops.size()) + " boundary loops, Euler " +
                               std::to_string(cell.mesh.euler_characteristic()) + ")");
    cell.mesh.add_to_system(system, species.index("membrane"));
    double sum = 0;
    for (const auto &e : cell.mesh.edges)
      sum += (cell.mesh.positions[e[0]] - cell.mesh.positions[e[1]]).norm();
    cell.mean_edge_length = sum / static_cast<double>(cell.mesh.edges.size());

    std::map<std::uint32_t, Vec> network_start;
    if (p.cytoskeleton)
      {
        // The whole cell's network, generated as build_whole_cell() does (same seed, density
        // and arrangement), in a scratch system: only the region's part becomes particles.
        ParticleSystem scratch(species);
        Network        whole;
        try
          {
            whole = assemble_in_cell(scratch,
                                     species.index("actin"),
                                     species.index("acp"),
                                     p.network,
                                     p.centre,
                                     p.radius,
                                     p.margin);
          }
        catch (const std::runtime_error &e)
          {
            throw ParameterError("Cytoskeleton/Actin number", e.what());
          }
        patch.network_beads     = whole.beads.size();
        patch.network_acps      = whole.acps.size();
        patch.network_filaments = whole.filaments.size();
        // The relaxed state's network must be this one, particle for particle (scratch ids
        // are the order build_whole_cell() creates them in).
        if (shape)
          {
            bool same = shape->network_size() == scratch.size();
            for (std::uint32_t id = 0; same && id < scratch.size(); ++id)
              same = shape->network_species(id) == scratch.species[scratch.index(id)];
            if (!same)
              throw ParameterError(
                  "Coupling/Rest shape",
                  pp.rest_shape_file + ": its network (" + std::to_string(shape->network_size()) +
                      " particles) is not the scene's (" + std::to_string(scratch.size()) +
                      "): another Cytoskeleton section or seed?");
            // Another seed gives a network of the same size and order: its particles lie
            // about a cell radius from the scene's, a relaxed one's within a fraction of it.
            std::vector<double> moved;
            for (std::uint32_t id = 0; id < scratch.size(); ++id)
              moved.push_back((shape->network_position(id) - position(scratch, id)).norm());
            std::nth_element(moved.begin(), moved.begin() + moved.size() / 2, moved.end());
            if (!moved.empty() && moved[moved.size() / 2] > 0.25 * p.radius)
              throw ParameterError("Coupling/Rest shape",
                                   pp.rest_shape_file + ": its network lies a median distance of " +
                                       std::to_string(moved[moved.size() / 2]) +
                                       " from the scene's as built: another Cytoskeleton seed?");
          }
        const auto placed = [&](const std::uint32_t id) {
          return shape ? shape->network_position(id) : position(scratch, id);
        };
        cell.network = cut_network(whole,
                                   scratch,
                                   system,
                                   keep,
                                   placed,
                                   species.index("actin"),
                                   species.index("acp"),
                                   network_start);
        cell.links   = link_to_membrane(system, *cell.network, cell.mesh.particle_id, p.link_reach);
      }

    patch.ids = cell.all_ids();
    for (std::size_t k = 0; k < patch.ids.size(); ++k)
      {
        patch.reference_positions.push_back(!shape ? position(system, patch.ids[k])
                                            : k < membrane_start.size()
                                                ? membrane_start[k]
                                                : network_start.at(patch.ids[k]));
        patch.distance.push_back((patch.reference_positions.back() - patch.centre).norm());
      }
    return patch;
  }

  CellTerms
  install_patch(CellPatch &patch, Engine &engine, const WholeCellParameters &p)
  {
    return install_cell_terms(patch.cell, engine, p, CellSurface::open);
  }

  void
  move_to_rest_shape(const CellPatch &patch, ParticleSystem &system)
  {
    if (!patch.rest_shape)
      return;
    for (std::size_t k = 0; k < patch.ids.size(); ++k)
      {
        const auto i = system.index(patch.ids[k]);
        system.x[i]  = patch.reference_positions[k].x();
        system.y[i]  = patch.reference_positions[k].y();
        system.z[i]  = patch.reference_positions[k].z();
        system.vx[i] = system.vy[i] = system.vz[i] = 0;
      }
  }
} // namespace cellmech::particles
