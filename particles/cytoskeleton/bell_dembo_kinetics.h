#pragma once
// Bell-Dembo binding and unbinding (paper eqs 9-10; Bell 1978, Dembo et al. 1988) between ligands
// (ACPs, or membrane particles for the filament-membrane links) and receptors (filament beads),
// as a EnginePlugin that edits the bond list of a BondHarmonic term (and, for ACPs, the
// ACP-filament bending angles and the cross-link torsions that go with each bond).
//
// Rates at the instantaneous ligand-receptor distance l (eq 9):
//   k_on(l)  = k0_on  exp(-sigma_on  (l - l0)^2 / (2 kBT)),
//   k_off(l) = k0_off exp(-sigma_off (l - l0)^2 / (2 kBT)),
// and per step of length dt (eq 10, read physically): a ligand with a free slot binds a free
// receptor closer than d_on with probability 1 - exp(-k_on dt); an existing bond LONGER than d_off
// breaks with probability 1 - exp(-k_off dt) (the paper prints l < d_off for both cases; a bond
// that breaks only when short is unphysical, see docs/cytoskeleton.md).
// Capacity: a ligand holds at most `ligand_capacity` receptors (2 for an ACP), a receptor at most
// `receptor_capacity` ligands of this hook (1: a bead holds one ACP); an ACP's two beads must lie
// on different filaments (a cross-link, not a loop).
//
// Both decisions of a step are taken on the state at the end of the step (before either is
// applied): a bond that breaks cannot re-form in the same step, and a new bond cannot break before
// its first full step, so each pair is a two-state Markov chain with transition probabilities
// p_on, p_off per step. Every draw is counter-based, keyed on (seed, step, stream, ligand id,
// receptor id) with the `binding` and `unbinding` streams, and competing successful draws for the
// same slot are resolved in the order of their random numbers (then ids), so the outcome does not
// depend on thread count, neighbour-list order, or a restart.

#include "particles/cytoskeleton/angle_harmonic.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/cytoskeleton/dihedral_torsion.h"
#include "particles/plugins/engine_plugin.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles::cytoskeleton
{
  inline constexpr std::uint32_t no_particle = std::numeric_limits<std::uint32_t>::max();

  /// Filament membership by particle id: the filament of each bead and its neighbours along the
  /// filament (no_particle where there is none, and for particles that are not beads).
  struct FilamentMap
  {
    std::vector<std::uint32_t> filament_of, previous, next;

    void
    resize(std::size_t n_ids)
    {
      filament_of.assign(n_ids, no_particle);
      previous.assign(n_ids, no_particle);
      next.assign(n_ids, no_particle);
    }
    bool
    is_bead(std::uint32_t id) const
    {
      return id < filament_of.size() && filament_of[id] != no_particle;
    }
    /// The neighbour a cross-link torsion uses: the next bead, or the previous one at the end.
    std::uint32_t
    torsion_neighbour(std::uint32_t id) const
    {
      return next[id] != no_particle ? next[id] : previous[id];
    }
  };

  struct BellDemboParameters
  {
    double       k0_on              = 26e-4;  ///< [1/time] binding rate at l = l0
    double       k0_off             = 26e-4;  ///< [1/time] unbinding rate at l = l0
    double       sigma_on           = 3.5e-4; ///< [energy/length^2] switch strength of binding
    double       sigma_off          = 3.5e-4; ///< [energy/length^2] switch strength of unbinding
    double       l0                 = 0.2;    ///< [length] reference distance of the rates
    double       d_on               = 0.25;   ///< [length] binding distance
    double       d_off              = 0.25;   ///< [length] unbinding distance
    double       kBT                = 1.0;
    double       rest_length        = 0.2; ///< [length] rest length of a new bond
    unsigned int ligand_capacity    = 2;
    unsigned int receptor_capacity  = 1;
    bool         distinct_filaments = true; ///< a ligand's receptors on different filaments
    /// No new cross-link between two filaments that a ligand of this hook links already (an
    /// assembly rule, not eq 9-10: the diffusive polymerization may use it so that ACPs join
    /// the network instead of doubling links within bundles; the static generator's first pass
    /// is the same rule). Not a declared parameter of this struct; default off.
    bool   one_crosslink_per_filament_pair = false;
    double ligand_angle = 1.5707963267948966; ///< [rad] rest angle filament-bead-ligand

    /// Declare/parse in the current subsection (ASPECT style); `cell` picks the filament-membrane
    /// defaults (capacity 1, sigma = 1e-4, the cell's switch strength).
    static void
    declare_parameters(dealii::ParameterHandler &prm, bool cell = false);
    void
    parse_parameters(dealii::ParameterHandler &prm);

    double
    binding_rate(double l) const;
    double
    unbinding_rate(double l) const;
  };

  class BellDemboKinetics : public EnginePlugin
  {
  public:
    /// `bonds` receives and loses the bonds; `angles` (may be null) the ligand-filament bending
    /// angles (neighbour, bead, ligand) of each bond; `torsion` (may be null) a dihedral
    /// (n1, b1, b2, n2) for each ligand holding two beads. The terms must outlive the hook.
    BellDemboKinetics(std::string                name,
                      const BellDemboParameters &parameters,
                      std::vector<std::uint32_t> ligand_ids,
                      std::vector<std::uint32_t> receptor_ids,
                      const FilamentMap         &filaments,
                      BondHarmonic              &bonds,
                      AngleHarmonic             *angles  = nullptr,
                      DihedralTorsion           *torsion = nullptr);

    std::string
    name() const override
    {
      return hook_name;
    }

    void
    setup(PluginContext &context) override;
    void
    end_of_step(PluginContext &context) override;
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    /// Bind (ligand, receptor) now, with its angles and torsion (the generator's polymerization
    /// uses this; capacity is the caller's business there).
    void
    bind(const ParticleSystem &system,
         const Box            &box,
         double                time,
         std::uint32_t         ligand,
         std::uint32_t         receptor);

    /// The paper's assembly order: cross-links first, dihedral constraints after. Attach the
    /// torsion term now (the hook was built without one) and add the dihedral of every current
    /// cross-link at its present geometry (phi0 = the dihedral now); later cross-links get theirs
    /// when they form. Returns the number of dihedrals added.
    std::size_t
    attach_torsion(const ParticleSystem &system,
                   const Box            &box,
                   double                time,
                   DihedralTorsion      &term);

    struct Counters
    {
      std::uint64_t bound_last_step = 0, unbound_last_step = 0;
      std::uint64_t bound_total = 0, unbound_total = 0;
    };
    const Counters &
    counters() const
    {
      return events;
    }
    const BellDemboParameters &
    parameters() const
    {
      return params;
    }
    /// Change the rates and distances from the next step on (a polymerization phase runs at an
    /// accelerated on-rate, the run after it at the model's). The capacity rules and the
    /// distinct-filament rule shape the bond list and cannot change (std::invalid_argument). The
    /// caller keeps d_on within the pair cutoff of the (ligand, receptor) species, which setup()
    /// checked for the parameters the hook was built with.
    void
    set_parameters(const BellDemboParameters &parameters);

  private:
    void
    count_occupancy();
    /// The dihedral (n1, first, second, n2) of a cross-link, at the present geometry.
    void
    add_torsion(const ParticleSystem &system,
                const Box            &box,
                double                time,
                std::uint32_t         first,
                std::uint32_t         second);

    std::string                hook_name;
    BellDemboParameters        params;
    std::vector<std::uint32_t> ligands, receptors;
    FilamentMap                filaments;
    BondHarmonic              &bonds;
    AngleHarmonic             *angles;
    DihedralTorsion           *torsion;
    std::vector<std::uint8_t>  role;        ///< by id: 0 none, 1 ligand, 2 receptor
    std::vector<std::uint8_t>  occupancy;   ///< by id: bonds of this hook's term
    std::vector<std::uint32_t> first_bound; ///< by ligand id: a receptor it holds
    Counters                   events;
  };
} // namespace cellmech::particles::cytoskeleton
