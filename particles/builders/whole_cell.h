#pragma once
// The whole cell of the indentation and microinjection cases (paper section 2.1, assembly order of
// section 2.1.3): a triangulated spherical membrane (particles/membrane) with the cross-linked
// filament network inside it (particles/cytoskeleton), linked to the membrane by harmonic bonds
// between membrane particles and their nearest free filament beads. The builder creates the
// particles; install() then creates every force term and kinetics hook from the current positions
// (stress-free membrane, as-built ACP and link rest lengths) and hands them to the engine.
//
// Scene blocks (declare_parameters): `Cell` (radius, vertices), `Membrane` (WLC-POW, bending, area,
// volume, viscosity, rupture), `Cytoskeleton` (the network generator's entries plus links), and
// `Cytoskeleton/ACP kinetics`, `Cytoskeleton/Link kinetics` (Bell-Dembo). Table 1 defaults.

#include "particles/core/particle_system.h"
#include "particles/cytoskeleton/network_generator.h"
#include "particles/membrane/membrane_area.h"
#include "particles/membrane/membrane_bending_kantor.h"
#include "particles/membrane/membrane_mesh.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/membrane/membrane_viscous_bonds.h"
#include "particles/membrane/membrane_volume.h"
#include "particles/membrane/membrane_wlc_pow.h"
#include "particles/plugins/engine_plugin.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class Engine;
  class LangevinThermostat;

  struct WholeCellParameters
  {
    double          radius   = 8.0; ///< Table 1
    unsigned int    vertices = 1500;
    Eigen::Vector3d centre   = Eigen::Vector3d::Zero(); ///< set by the case, not a scene entry
    double          kBT      = 1.0;                     ///< set by the case from Pair DPD/kBT
    /// The viscous bonds' noise temperature: kBT, or 0 without thermal noise (set by the case
    /// from PairDpd::Parameters::noise_kBT).
    double noise_kBT = 1.0;

    // Membrane (eq 6, 8; Table 1): each term's own parameters, declared by the term.
    MembraneWlcPow::Parameters        wlc{1.0, 100, 0.45, 2};
    double                            max_length = 0; ///< l_max at the mean rest length; 0: x0
    MembraneBendingKantor::Parameters bending{65};
    MembraneArea::Parameters          area;
    MembraneVolume::Parameters        volume;
    MembraneViscousBonds::Parameters  viscous{1.0, 5, 1.0 / 3.0};
    MembraneRupture::Parameters       rupture; ///< `stop` is the case's choice

    // Cytoskeleton.
    bool                              cytoskeleton = true;
    cytoskeleton::NetworkParameters   network;
    double                            margin                 = 0.5;
    double                            max_bond_length        = 1.0;
    double                            link_reach             = 1.0;
    double                            link_stiffness         = 8e3;
    bool                              acp_kinetics           = true;
    bool                              link_kinetics          = true;
    bool                              link_after_contraction = false;
    cytoskeleton::BellDemboParameters acp_binding;
    cytoskeleton::BellDemboParameters link_binding = cytoskeleton::membrane_link_parameters();

    /// Declares the top-level subsections Cell, Membrane and Cytoskeleton.
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError for values that are jointly impossible.
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// How a case relaxes the cell it built (entries of the case's `Relaxation` subsection): the
  /// as-built ACP bonds shrink at `shrink_rate` until the network has contracted (then the
  /// membrane is linked to it, see CellAssembly), under a Langevin friction that damps the
  /// energy this releases (LangevinThermostat; the case switches it off after the relaxation).
  struct CellAssemblyParameters
  {
    double shrink_rate = 0;  ///< length/step; 0: the ACP bonds keep their built length
    double friction    = 10; ///< mass/time; 0: no damping

    /// Declares "Rest length shrink rate" and "Friction" in the current subsection.
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  struct WholeCell
  {
    MembraneMesh                         mesh;
    std::optional<cytoskeleton::Network> network;
    /// (membrane id, bead id): as built, or as made after the contraction (then empty before it).
    std::vector<std::array<std::uint32_t, 2>> links;
    bool   linked           = false; ///< the links exist (set by install() and CellAssembly)
    double mean_edge_length = 0;

    // Set by install(); owned by the engine.
    MembraneWlcPow             *wlc        = nullptr;
    MembraneViscousBonds       *viscous    = nullptr;
    MembraneRupture            *rupture    = nullptr;
    MembraneVolume             *volume     = nullptr;
    MembraneArea               *area       = nullptr;
    cytoskeleton::BondHarmonic *acp_bonds  = nullptr;
    cytoskeleton::BondHarmonic *link_bonds = nullptr;

    const std::vector<std::uint32_t> &
    membrane_ids() const
    {
      return mesh.particle_id;
    }
    /// Membrane, bead and ACP ids.
    std::vector<std::uint32_t>
    all_ids() const;
    /// Beads and ACPs (the cytoskeleton particles of the strain analysis).
    std::vector<std::uint32_t>
    cytoskeleton_ids() const;
  };

  /// The species of a whole-cell scene, all of unit mass: the cell's own ("membrane", "actin",
  /// "acp") followed by the scene's tools (probe, substrate, pipettes), in this order.
  SpeciesTable
  whole_cell_species(const std::vector<std::string> &tools);

  /// Create the cell's particles: species "membrane", "actin" and "acp" must be in the table.
  /// Throws ParameterError (e.g. "Cytoskeleton/Actin number" when the filaments do not fit).
  WholeCell
  build_whole_cell(ParticleSystem &system, const WholeCellParameters &parameters);

  /// Create the force terms and hooks of the cell from the current state and add them to the
  /// engine (call before Engine::setup()).
  void
  install(WholeCell &cell, Engine &engine, const WholeCellParameters &parameters);

  /// The terms and hooks install_cell_terms() created, owned by the engine (nullptr: not created),
  /// for a caller that adjusts them later (e.g. the coupling's per-interaction weights).
  struct CellTerms
  {
    MembraneWlcPow                  *wlc             = nullptr;
    MembraneBendingKantor           *bending         = nullptr;
    MembraneArea                    *area            = nullptr;
    MembraneVolume                  *volume          = nullptr;
    MembraneViscousBonds            *viscous         = nullptr;
    MembraneRupture                 *rupture         = nullptr;
    cytoskeleton::BondHarmonic      *filament_bonds  = nullptr;
    cytoskeleton::AngleHarmonic     *filament_angles = nullptr;
    cytoskeleton::BondHarmonic      *acp_bonds       = nullptr;
    cytoskeleton::AngleHarmonic     *acp_angles      = nullptr;
    cytoskeleton::DihedralTorsion   *torsion         = nullptr;
    cytoskeleton::BondHarmonic      *link_bonds      = nullptr;
    cytoskeleton::BellDemboKinetics *acp_kinetics    = nullptr;
    cytoskeleton::BellDemboKinetics *link_kinetics   = nullptr;
  };

  /// A closed membrane encloses a volume and has a total area to hold; an open one (a patch of
  /// the membrane, the rest of the cell elsewhere) has neither.
  enum class CellSurface
  {
    closed,
    open
  };

  /// install() with the created terms returned; for an open surface without the global area and
  /// volume terms (every other term is local: bonds, dihedrals, links, the network).
  CellTerms
  install_cell_terms(WholeCell                 &cell,
                     Engine                    &engine,
                     const WholeCellParameters &parameters,
                     CellSurface                surface);

  /// The cell's assembly as a plugin: at setup and after every step until it is done, the as-built
  /// ACP bonds shrink by `shrink_rate` towards the ACP rest length; once none is above it, the
  /// membrane is linked to the network at the current positions (force-free) if the scene
  /// deferred the links (`Cytoskeleton/Link after contraction`). Done at once for a bare membrane
  /// or without a shrink. With `stop_when_assembled` it ends Engine::run when done (a phase that
  /// waits for the assembly); the plugin stays inert afterwards.
  class CellAssembly : public EnginePlugin
  {
  public:
    CellAssembly(WholeCell                 &cell,
                 const WholeCellParameters &parameters,
                 double                     shrink_rate,
                 bool                       stop_when_assembled);

    std::string
    name() const override
    {
      return "cell assembly";
    }
    void
    setup(PluginContext &context) override
    {
      end_of_step(context);
    }
    void
    end_of_step(PluginContext &context) override;
    std::optional<std::string>
    stop_request() const override;
    /// Whether and when it was done, and the links it made (the cell's `linked` and `links`;
    /// the link bonds themselves are the link term's state).
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    bool
    assembled() const
    {
      return done;
    }
    /// The engine step after which the assembly was done (the step count at setup when it was
    /// done at once).
    std::uint64_t
    assembled_at_step() const
    {
      return done_step;
    }

  private:
    WholeCell                 &cell;
    const WholeCellParameters &parameters;
    double                     shrink_rate;
    bool                       stop_when_assembled;
    bool                       done      = false;
    std::uint64_t              done_step = 0;
  };

  /// Species mask of the cell's own species (membrane, actin, acp) in `species`.
  std::vector<bool>
  whole_cell_mask(const SpeciesTable &species);

  /// Add the relaxation's Langevin damping of the cell's particles to the engine (nullptr when
  /// `friction` is 0); the caller switches it off with set_friction(0) when the relaxation ends.
  LangevinThermostat *
  add_relaxation_damping(Engine &engine, const SpeciesTable &species, double friction, double kBT);

  /// Centre of mass (unwrapped positions are not needed: the cell scenes are open boxes).
  Eigen::Vector3d
  centroid(const ParticleSystem &system, const std::vector<std::uint32_t> &ids);
} // namespace cellmech::particles
