#pragma once
// Generalized Maxwell (Prony series) solid in small strain:
//   sigma = K tr(eps) I + 2 G_inf dev(eps) + sum_k 2 G_k (dev(eps) - q_k),
//   dq_k/dt = (dev(eps) - q_k) / tau_k,
// with q_k the viscous (deviatoric) strain of branch k. The bulk response is elastic: cells and
// gels relax in shear while their volume is held by the water they contain.
//
// This header has no deal.II dependency so that analysis code and cases can use the analytic
// moduli without the finite-element headers.
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellmech::continuum
{
  /// Bad continuum input: names the parameter and the reason, so that a case can turn it into
  /// InputError::at(file, line, parameter, reason).
  class ContinuumInputError : public std::invalid_argument
  {
  public:
    ContinuumInputError(std::string parameter, std::string reason);
    const std::string &
    parameter() const
    {
      return parameter_;
    }
    const std::string &
    reason() const
    {
      return reason_;
    }

  private:
    std::string parameter_;
    std::string reason_;
  };

  struct MaxwellBranch
  {
    double shear_modulus   = 0; ///< G_k
    double relaxation_time = 0; ///< tau_k
  };

  struct Material
  {
    double                     long_term_shear_modulus = 1.0; ///< G_inf
    double                     poisson_ratio           = 0.3; ///< with respect to G_inf
    double                     bulk_modulus = 0; ///< when > 0 it replaces the Poisson ratio
    std::vector<MaxwellBranch> branches;

    double
    bulk() const;
    double
    instantaneous_shear_modulus() const;
    /// Poisson ratio with respect to G_inf (from the bulk modulus where that is given).
    double
    long_term_poisson_ratio() const;
    /// Young's moduli 2 G (1 + nu) of the relaxed and of the instantaneous response, both with the
    /// long-term Poisson ratio (what the indentation and aspiration cases compare with).
    double
    long_term_young_modulus() const;
    double
    instantaneous_young_modulus() const;
    /// Shear relaxation modulus G(t) = G_inf + sum G_k exp(-t/tau_k).
    double
    relaxation_shear_modulus(double t) const;
    /// Complex shear modulus G*(omega) = G_inf + sum G_k i omega tau_k / (1 + i omega tau_k).
    std::complex<double>
    complex_shear_modulus(double omega) const;
    /// Effective shear modulus of one implicit step of the internal-variable ODE with BDF
    /// coefficient alpha (dq/dt ~ alpha q + ...): G_inf + sum G_k alpha tau_k / (1 + alpha tau_k).
    /// alpha -> infinity gives the instantaneous modulus.
    double
    algorithmic_shear_modulus(double alpha) const;

    /// Throws ContinuumInputError for a non-positive modulus, tau_k <= 0, or nu outside (-1, 0.5);
    /// nu close to 0.5 is refused unless `locking_free` (displacement-only elements lock).
    void
    validate(bool locking_free) const;
  };

  /// Prony series fitted to storage and loss moduli G'(f), G''(f): the relaxation times are fixed
  /// on a logarithmic grid (`branches_per_decade` over the frequency range of the data), the moduli
  /// G_inf >= 0, G_k >= 0 follow from a non-negative least-squares fit of the relative residuals.
  /// A `min_relaxation_time` T > 0 replaces the grid's times below T by one time T: a staggered
  /// coupling resolves a branch only if its window is short against the branch's time. A finite
  /// `fixed_long_term_modulus` is G_inf as given (an equilibrium modulus measured otherwise, or
  /// the plateau of the data's lowest frequency): the branches alone are fitted.
  struct PronyFit
  {
    Material     material;               ///< only the branches with G_k > 0
    double       relative_rms_error = 0; ///< of |G*_fit - G*_data| / |G*_data|
    unsigned int grid_branches      = 0; ///< relaxation times on the grid (branches kept <= this)
    /// Times of the logarithmic grid below the minimum relaxation time, replaced by one at it.
    unsigned int grid_times_below_minimum = 0;
    /// The least-squares G_inf was 0 and was raised to its floor, 1e-6 of the largest modulus (a
    /// solid needs G_inf > 0): the data look fluid at the lowest frequencies.
    bool long_term_modulus_floored = false;
  };
  PronyFit
  fit_prony_series(const std::vector<double> &frequency_hz,
                   const std::vector<double> &storage_modulus,
                   const std::vector<double> &loss_modulus,
                   double                     branches_per_decade,
                   double                     poisson_ratio,
                   double                     min_relaxation_time = 0,
                   double fixed_long_term_modulus = std::numeric_limits<double>::quiet_NaN());
} // namespace cellmech::continuum
