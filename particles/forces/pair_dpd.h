#pragma once
// DPD pair forces (Groot & Warren 1997; paper eqs 1-4) between all listed pairs:
//   F_ij = [ a_ij w  -  gamma_ij w^2 (r^ . v_ij)  +  sigma_ij w xi_ij / sqrt(dt) ] r^,
//   w = 1 - r/rc_ij,  sigma_ij^2 = 2 gamma_ij kBT,
// with xi_ij a unit-variance variate keyed on (seed, step, min id, max id). The species x species
// table of (a, gamma, rc) comes from the scene; a pair marked `none` is never listed.
//
// Particle weights (set_particle_weights; the weight field of particles/core/weight_field.h
// sampled per particle) scale each pair by w_ij = (w_i + w_j) / 2: a and gamma times w_ij, sigma
// times sqrt(w_ij), so that sigma^2 = 2 (w_ij gamma) kBT still holds pair by pair. Under force
// blending the conservative part on particle i is a w_i instead (the list holds every pair twice,
// once from each side), as the bonded terms weigh their members. The weights are kept by particle
// id and follow the particles through every reorder.

#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  struct DpdCoefficients
  {
    double a     = 0; ///< conservative repulsion
    double gamma = 0; ///< dissipation
    double rc    = 0; ///< cutoff; 0 = the pair does not interact
  };

  class PairDpd : public ForceTerm
  {
  public:
    struct Parameters
    {
      double kBT = 1.0;
      /// false: every random force of the scene is off (its friction stays) while kBT keeps its
      /// place in the constitutive laws; see noise_kBT().
      bool        thermal_noise = true;
      std::string interactions; ///< "A-B: a/gamma/rc; C-D: none; ..."
      std::string
          default_interaction; ///< applied to unlisted pairs; "required" makes them an error

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);

      /// The temperature of the fluctuations: kBT, or 0 without thermal noise. Every thermostat
      /// of a scene (DPD pairs, viscous bonds, Langevin friction, the handshake's friction) takes
      /// this one, the WLC springs and the binding kinetics take kBT.
      double
      noise_kBT() const
      {
        return thermal_noise ? kBT : 0.0;
      }
    };

    /// Build the coefficient table; throws ParameterError naming "Pair DPD/Interactions".
    PairDpd(const Parameters &parameters, const SpeciesTable &species);

    /// Direct construction from a table (tests, builders): coefficients[a * n + b].
    PairDpd(double kBT, std::size_t n_species, std::vector<DpdCoefficients> coefficients);

    std::string
    name() const override
    {
      return "pair dpd";
    }

    const char *
    timer_section() const override
    {
      return "pairs";
    }

    void
    request_cutoffs(PairCutoffTable &table) const override;

    void
    compute(const ForceContext &context, ForceBuffer &forces) override;

    /// Weigh the pairs by the particles' weights, indexed by global particle id (ids past the end
    /// weigh 1); each in [0, 1]. An empty vector makes the term unweighted again (the kernel of
    /// before, bit for bit).
    /// Under Blending::force the conservative part on each particle is weighed by that
    /// particle's weight alone (the dissipative and random parts stay by pair, so that
    /// fluctuation-dissipation holds pair by pair); Newton's third law then no longer holds where
    /// the weights differ.
    void
    set_particle_weights(std::vector<double> weight_by_particle_id,
                         Blending            blending = Blending::energy);
    const std::vector<double> &
    particle_weights() const
    {
      return weight_by_id;
    }
    Blending
    blending() const
    {
      return blend;
    }

    /// The particle weights, the term's only state (nothing is written when unweighted; a
    /// checkpoint without them reads back unweighted).
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    const DpdCoefficients &
    coefficients(std::size_t a, std::size_t b) const
    {
      return table[a * n_species + b];
    }
    double
    temperature() const
    {
      return kBT;
    }

    /// Force on particle a from particle b for separation d = r_a - r_b and relative velocity
    /// v = v_a - v_b, with the random variate xi; the reference the kernels are tested against.
    static void
    pair_force(const DpdCoefficients &c,
               double                 kBT,
               double                 time_step,
               const double           d[3],
               const double           v[3],
               double                 xi,
               double                 f[3]);

    /// Conservative pair energy a rc/2 (1 - r/rc)^2.
    static double
    pair_energy(const DpdCoefficients &c, double r);

  private:
    void
    check_symmetric_table() const;

    double                       kBT;
    std::size_t                  n_species;
    std::vector<DpdCoefficients> table;
    /// Share of the particle blocks each thread takes, adapted to the threads' measured speed
    /// (see compute()); empty until the first call with more than one thread.
    std::vector<double> thread_share;
    std::vector<double> weight_by_id; ///< empty: unweighted
    Blending            blend = Blending::energy;
    std::vector<float>  weight_by_index; ///< the kernel's copy, by particle index
  };
} // namespace cellmech::particles
