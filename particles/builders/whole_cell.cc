#include "particles/builders/whole_cell.h"

#include "particles/core/parameter_error.h"
#include "particles/cytoskeleton/bell_dembo_kinetics.h"
#include "particles/engine.h"
#include "particles/forces/langevin_thermostat.h"
#include "particles/membrane/membrane_area.h"
#include "particles/membrane/membrane_bending_kantor.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/membrane/membrane_viscous_bonds.h"
#include "particles/membrane/membrane_volume.h"
#include "particles/membrane/membrane_wlc_pow.h"

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <stdexcept>

namespace cellmech::particles
{
  using namespace cytoskeleton;

  void
  WholeCellParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    prm.enter_subsection("Cell");
    prm.declare_entry("Radius", "8", Double(0.0), "[length] Radius of the cell (Table 1: 8).");
    prm.declare_entry("Membrane vertices",
                      "1500",
                      Integer(12),
                      "[count] Membrane particles (vertices of the triangulated sphere); sets the "
                      "mean edge length l0 (1500 on radius 8: about 0.79).");
    prm.leave_subsection();

    prm.enter_subsection("Membrane");
    MembraneWlcPow::Parameters::declare_parameters(prm);
    prm.declare_entry("Maximum length",
                      "0",
                      Double(0.0),
                      "[length] l_max of the WLC bonds at the mean rest length l0 (Figure 4D: "
                      "0.6-1.2); sets x0 = l0 / l_max. 0: use x0.");
    MembraneBendingKantor::Parameters::declare_parameters(prm);
    MembraneArea::Parameters::declare_parameters(prm);
    MembraneVolume::Parameters::declare_parameters(prm);
    MembraneViscousBonds::Parameters::declare_parameters(prm);
    MembraneRupture::Parameters::declare_parameters(prm);
    prm.leave_subsection();

    prm.enter_subsection("Cytoskeleton");
    prm.declare_entry("Enabled",
                      "true",
                      Bool(),
                      "Build the filament network inside the membrane (false: a bare membrane).");
    NetworkParameters::declare_parameters(prm);
    prm.declare_entry("Membrane margin",
                      "0.5",
                      Double(0.0),
                      "[length] The filaments stay this far inside the membrane.");
    prm.declare_entry("Max bond length",
                      "1.0",
                      Double(0.0),
                      "[length] A network bond longer than this stops the run (over-stretched).");
    prm.declare_entry("Link reach",
                      "1.0",
                      Double(0.0),
                      "[length] A membrane particle is linked to its nearest free bead closer "
                      "than this.");
    prm.declare_entry("Link spring constant",
                      "8000",
                      Double(0.0),
                      "[energy/length^2] k of the membrane-filament links (U = k (r - r0)^2; "
                      "default k_A of Table 1).");
    prm.declare_entry("Link after contraction",
                      "false",
                      Bool(),
                      "Link the membrane to the network only once the as-built ACP bonds have "
                      "shrunk to their rest length (the network contracts first, then the links "
                      "form at their current length; few form: 10 on the default cell, whose "
                      "network pulls away from the membrane). false: link at generation; a "
                      "contracting network then drags the linked vertices inward (dents of up "
                      "to 2.3 on radius 8), which tore a 5000-vertex membrane "
                      "(docs/wholecell.md).");
    prm.enter_subsection("ACP kinetics");
    prm.declare_entry("Enabled", "true", Bool(), "Bell-Dembo binding and unbinding of ACPs.");
    BellDemboParameters::declare_parameters(prm, false);
    prm.leave_subsection();
    prm.enter_subsection("Link kinetics");
    prm.declare_entry(
        "Enabled", "true", Bool(), "Bell-Dembo binding and unbinding of the membrane links.");
    BellDemboParameters::declare_parameters(prm, true);
    prm.leave_subsection();
    prm.leave_subsection();
  }

  void
  WholeCellParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Cell");
    radius   = prm.get_double("Radius");
    vertices = static_cast<unsigned int>(prm.get_integer("Membrane vertices"));
    prm.leave_subsection();
    prm.enter_subsection("Membrane");
    wlc.parse_parameters(prm);
    max_length = prm.get_double("Maximum length");
    bending.parse_parameters(prm);
    area.parse_parameters(prm);
    volume.parse_parameters(prm);
    viscous.parse_parameters(prm);
    rupture.parse_parameters(prm);
    prm.leave_subsection();
    prm.enter_subsection("Cytoskeleton");
    cytoskeleton = prm.get_bool("Enabled");
    network.parse_parameters(prm);
    margin                 = prm.get_double("Membrane margin");
    max_bond_length        = prm.get_double("Max bond length");
    link_reach             = prm.get_double("Link reach");
    link_stiffness         = prm.get_double("Link spring constant");
    link_after_contraction = prm.get_bool("Link after contraction");
    prm.enter_subsection("ACP kinetics");
    acp_kinetics = prm.get_bool("Enabled");
    acp_binding.parse_parameters(prm);
    prm.leave_subsection();
    prm.enter_subsection("Link kinetics");
    link_kinetics = prm.get_bool("Enabled");
    link_binding.parse_parameters(prm);
    prm.leave_subsection();
    prm.leave_subsection();

    if (!(wlc.x0 > 0 && wlc.x0 < 1))
      throw ParameterError("Membrane/x0", "must lie strictly between 0 and 1");
    if (!(radius > margin + 1.0))
      throw ParameterError("Cell/Radius", "must exceed Cytoskeleton/Membrane margin by 1");
    // The mean edge length of a sphere of `vertices` vertices (2V - 4 equilateral triangles).
    const double area = 4 * M_PI * radius * radius;
    const double l0   = std::sqrt(4 * area / (std::sqrt(3.0) * (2.0 * vertices - 4)));
    if (max_length > 0 && !(max_length > 1.05 * l0))
      throw ParameterError("Membrane/Maximum length",
                           "must exceed the mean rest length l0 = " + std::to_string(l0) +
                               " by 5 % (use more Cell/Membrane vertices for a shorter l_max)");
    if (!(rupture.threshold * (max_length > 0 ? l0 / max_length : wlc.x0) < 1.0))
      throw ParameterError("Membrane/Rupture threshold",
                           "must be below l_max / l0 (the WLC bond diverges at l_max)");
    acp_binding.rest_length  = network.acp_rest_length;
    acp_binding.ligand_angle = network.acp_angle;
  }

  std::vector<std::uint32_t>
  WholeCell::all_ids() const
  {
    std::vector<std::uint32_t> ids = mesh.particle_id;
    const auto                 c   = cytoskeleton_ids();
    ids.insert(ids.end(), c.begin(), c.end());
    return ids;
  }

  std::vector<std::uint32_t>
  WholeCell::cytoskeleton_ids() const
  {
    std::vector<std::uint32_t> ids;
    if (network)
      {
        ids = network->beads;
        ids.insert(ids.end(), network->acps.begin(), network->acps.end());
      }
    return ids;
  }

  SpeciesTable
  whole_cell_species(const std::vector<std::string> &tools)
  {
    SpeciesTable species;
    for (const char *name : {"membrane", "actin", "acp"})
      species.add(name, 1.0);
    for (const auto &name : tools)
      species.add(name, 1.0);
    return species;
  }


  WholeCell
  build_whole_cell(ParticleSystem &system, const WholeCellParameters &p)
  {
    const auto &species = system.species_table();
    for (const char *name : {"membrane", "actin", "acp"})
      if (!species.contains(name))
        throw std::invalid_argument(std::string("whole cell: the species table lacks '") + name +
                                    "'");
    WholeCell cell;
    cell.mesh = sphere_mesh(p.radius, p.vertices, p.centre);
    cell.mesh.add_to_system(system, species.index("membrane"));
    double sum = 0;
    for (const auto &e : cell.mesh.edges)
      sum += (cell.mesh.positions[e[0]] - cell.mesh.positions[e[1]]).norm();
    cell.mean_edge_length = sum / static_cast<double>(cell.mesh.edges.size());
    if (p.cytoskeleton)
      {
        try
          {
            cell.network = assemble_in_cell(system,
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
        cell.links = link_to_membrane(system, *cell.network, cell.mesh.particle_id, p.link_reach);
      }
    return cell;
  }

  namespace
  {
    double
    distance(const ParticleSystem &system, std::uint32_t id_a, std::uint32_t id_b)
    {
      const auto a = system.index(id_a), b = system.index(id_b);
      return std::sqrt(std::pow(system.x[a] - system.x[b], 2) +
                       std::pow(system.y[a] - system.y[b], 2) +
                       std::pow(system.z[a] - system.z[b], 2));
    }

    /// Add cell.links to the link term at their current lengths (force-free).
    void
    add_links_at_current_length(WholeCell &cell, const ParticleSystem &system)
    {
      for (const auto &l : cell.links)
        cell.link_bonds->add_bond(l[0], l[1], distance(system, l[0], l[1]));
    }
  } // namespace

  void
  install(WholeCell &cell, Engine &engine, const WholeCellParameters &p)
  {
    install_cell_terms(cell, engine, p, CellSurface::closed);
  }

  CellTerms
  install_cell_terms(WholeCell                 &cell,
                     Engine                    &engine,
                     const WholeCellParameters &p,
                     const CellSurface          surface)
  {
    ParticleSystem &system = engine.system();
    const Box      &box    = engine.box();
    CellTerms       made;
    // The engine owns each term; keep its address for the caller before handing it over.
    auto add = [&engine](auto term) {
      auto *raw = term.get();
      engine.add_force_term(std::move(term));
      return raw;
    };

    MembraneWlcPow::Parameters wp = p.wlc;
    wp.kBT                        = p.kBT;
    if (p.max_length > 0)
      wp.x0 = cell.mean_edge_length / p.max_length;
    wp.stress_free = true;
    made.wlc = cell.wlc = add(std::make_unique<MembraneWlcPow>(cell.mesh, system, box, wp));

    MembraneBendingKantor::Parameters bp = p.bending;
    bp.stress_free                       = true;
    made.bending = add(std::make_unique<MembraneBendingKantor>(cell.mesh, system, box, bp));

    if (surface == CellSurface::closed)
      {
        made.area = cell.area = add(std::make_unique<MembraneArea>(cell.mesh, system, box, p.area));
        made.volume           = cell.volume =
            add(std::make_unique<MembraneVolume>(cell.mesh, system, box, p.volume));
      }

    if (p.viscous.eta_m > 0)
      {
        MembraneViscousBonds::Parameters vb = p.viscous;
        vb.kBT                              = p.noise_kBT;
        made.viscous                        = cell.viscous =
            add(std::make_unique<MembraneViscousBonds>(cell.mesh, system, vb));
      }

    auto rupture = std::make_unique<MembraneRupture>(*cell.wlc, cell.viscous, p.rupture);
    made.rupture = cell.rupture = rupture.get();
    engine.add_plugin(std::move(rupture));

    if (!cell.network)
      return made;
    Network &net         = *cell.network;
    auto     terms       = make_network_terms(net, p.network, p.max_bond_length);
    made.filament_bonds  = add(std::move(terms.filament_bonds));
    made.filament_angles = add(std::move(terms.filament_angles));
    made.acp_bonds = cell.acp_bonds = add(std::move(terms.acp_bonds));
    made.acp_angles                 = add(std::move(terms.acp_angles));
    made.torsion                    = add(std::move(terms.torsion));

    // Links start at their built length (force-free), and may stretch to twice the reach before
    // the run counts them as over-stretched.
    auto links = std::make_unique<BondHarmonic>(
        "membrane links", p.link_stiffness, std::max(p.max_bond_length, 2 * p.link_reach));
    cell.link_bonds = links.get();
    cell.linked     = !p.link_after_contraction;
    if (cell.linked)
      add_links_at_current_length(cell, system);
    else
      cell.links.clear();
    made.link_bonds = add(std::move(links));

    if (p.acp_kinetics)
      {
        BellDemboParameters b = p.acp_binding;
        b.kBT                 = p.kBT;
        made.acp_kinetics     = engine.attach(std::make_unique<BellDemboKinetics>("acp kinetics",
                                                                              b,
                                                                              net.acps,
                                                                              net.beads,
                                                                              net.map,
                                                                              *cell.acp_bonds,
                                                                              made.acp_angles,
                                                                              made.torsion));
      }
    if (p.link_kinetics)
      {
        BellDemboParameters b = p.link_binding;
        b.kBT                 = p.kBT;
        made.link_kinetics =
            engine.attach(std::make_unique<BellDemboKinetics>("membrane link kinetics",
                                                              b,
                                                              cell.mesh.particle_id,
                                                              net.beads,
                                                              net.map,
                                                              *cell.link_bonds));
      }
    return made;
  }

  CellAssembly::CellAssembly(WholeCell                 &cell,
                             const WholeCellParameters &parameters,
                             const double               shrink_rate,
                             const bool                 stop_when_assembled)
      : cell(cell)
      , parameters(parameters)
      , shrink_rate(shrink_rate)
      , stop_when_assembled(stop_when_assembled)
  {
  }

  void
  CellAssembly::end_of_step(PluginContext &context)
  {
    if (done)
      return;
    if (cell.network)
      {
        // Without a shrink the as-built rest lengths stay: there is no contraction to wait for.
        const std::size_t above = shrink_rate > 0
                                      ? cell.acp_bonds->shrink_rest_lengths(
                                            parameters.network.acp_rest_length, shrink_rate)
                                      : 0;
        if (above > 0)
          return;
        if (!cell.linked)
          {
            cell.links = link_to_membrane(
                context.system, *cell.network, cell.mesh.particle_id, parameters.link_reach);
            add_links_at_current_length(cell, context.system);
            cell.linked = true;
          }
      }
    done      = true;
    done_step = context.step;
  }

  void
  CellAssembly::write_state(io::Hdf5File &file, const std::string &group) const
  {
    file.write(group + "done_step_linked",
               std::vector<std::uint64_t>{done, done_step, cell.linked});
    std::vector<std::uint32_t> ids;
    for (const auto &link : cell.links)
      ids.insert(ids.end(), link.begin(), link.end());
    file.write(group + "links", ids);
  }

  void
  CellAssembly::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const auto state = file.read<std::uint64_t>(group + "done_step_linked");
    if (state.size() != 3)
      throw std::runtime_error(file.path().string() + ": " + group +
                               "done_step_linked: 3 values expected");
    done           = state[0] != 0;
    done_step      = state[1];
    cell.linked    = state[2] != 0;
    const auto ids = file.read<std::uint32_t>(group + "links");
    cell.links.clear();
    for (std::size_t k = 0; k + 1 < ids.size(); k += 2)
      cell.links.push_back({ids[k], ids[k + 1]});
  }

  std::optional<std::string>
  CellAssembly::stop_request() const
  {
    if (stop_when_assembled && done)
      return "cell assembled";
    return std::nullopt;
  }

  void
  CellAssemblyParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("Rest length shrink rate",
                      "0",
                      dealii::Patterns::Double(0.0),
                      "[length/step] As-built ACP bonds approach the ACP rest length this fast "
                      "(0: they keep their built length, and the network the cell's shape); the "
                      "membrane is linked to the network when they all have if "
                      "Cytoskeleton/Link after contraction is set.");
    LangevinThermostat::Parameters::declare_parameters(
        prm,
        "10",
        "on the cell's particles during the relaxation only: removes the energy the shrinking "
        "ACP bonds release, which the DPD thermostat barely damps (docs/wholecell.md).");
  }

  void
  CellAssemblyParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    shrink_rate = prm.get_double("Rest length shrink rate");
    LangevinThermostat::Parameters damping;
    damping.parse_parameters(prm);
    friction = damping.friction;
  }

  std::vector<bool>
  whole_cell_mask(const SpeciesTable &species)
  {
    std::vector<bool> mask(species.size(), false);
    for (const char *n : {"membrane", "actin", "acp"})
      mask[species.index(n)] = true;
    return mask;
  }

  LangevinThermostat *
  add_relaxation_damping(Engine &engine, const SpeciesTable &species, double friction, double kBT)
  {
    if (!(friction > 0))
      return nullptr;
    auto  term = std::make_unique<LangevinThermostat>(whole_cell_mask(species),
                                                     LangevinThermostat::Parameters{friction, kBT});
    auto *raw  = term.get();
    engine.add_force_term(std::move(term));
    return raw;
  }

  Eigen::Vector3d
  centroid(const ParticleSystem &system, const std::vector<std::uint32_t> &ids)
  {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto id : ids)
      {
        const auto i = system.index(id);
        c += Eigen::Vector3d(system.x[i], system.y[i], system.z[i]);
      }
    return ids.empty() ? c : Eigen::Vector3d(c / static_cast<double>(ids.size()));
  }
} // namespace cellmech::particles
