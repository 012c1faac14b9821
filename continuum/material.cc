#include "continuum/material.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellmech::continuum
{
  ContinuumInputError::ContinuumInputError(std::string parameter, std::string reason)
      : std::invalid_argument(parameter + ": " + reason)
      , parameter_(std::move(parameter))
      , reason_(std::move(reason))
  {
  }

  double
  Material::bulk() const
  {
    if (bulk_modulus > 0)
      return bulk_modulus;
    return 2.0 * long_term_shear_modulus * (1.0 + poisson_ratio) /
           (3.0 * (1.0 - 2.0 * poisson_ratio));
  }

  double
  Material::long_term_poisson_ratio() const
  {
    if (!(bulk_modulus > 0))
      return poisson_ratio;
    return (3 * bulk_modulus - 2 * long_term_shear_modulus) /
           (2 * (3 * bulk_modulus + long_term_shear_modulus));
  }

  double
  Material::long_term_young_modulus() const
  {
    return 2 * long_term_shear_modulus * (1 + long_term_poisson_ratio());
  }

  double
  Material::instantaneous_young_modulus() const
  {
    return 2 * instantaneous_shear_modulus() * (1 + long_term_poisson_ratio());
  }

  double
  Material::instantaneous_shear_modulus() const
  {
    double g = long_term_shear_modulus;
    for (const auto &b : branches)
      g += b.shear_modulus;
    return g;
  }

  double
  Material::relaxation_shear_modulus(const double t) const
  {
    double g = long_term_shear_modulus;
    for (const auto &b : branches)
      g += b.shear_modulus * std::exp(-t / b.relaxation_time);
    return g;
  }

  std::complex<double>
  Material::complex_shear_modulus(const double omega) const
  {
    std::complex<double> g = long_term_shear_modulus;
    for (const auto &b : branches)
      {
        const std::complex<double> iwt(0.0, omega * b.relaxation_time);
        g += b.shear_modulus * iwt / (1.0 + iwt);
      }
    return g;
  }

  double
  Material::algorithmic_shear_modulus(const double alpha) const
  {
    double g = long_term_shear_modulus;
    for (const auto &b : branches)
      {
        const double at = alpha * b.relaxation_time;
        g += std::isinf(alpha) ? b.shear_modulus : b.shear_modulus * at / (1.0 + at);
      }
    return g;
  }

  void
  Material::validate(const bool locking_free) const
  {
    if (!(long_term_shear_modulus > 0))
      throw ContinuumInputError("Long-term shear modulus",
                                "must be positive (got " + std::to_string(long_term_shear_modulus) +
                                    "); a fluid-like solid needs a small positive G_inf");
    for (std::size_t k = 0; k < branches.size(); ++k)
      {
        if (!(branches[k].shear_modulus > 0))
          throw ContinuumInputError("Branch shear moduli",
                                    "branch " + std::to_string(k + 1) +
                                        ": the modulus must be positive (got " +
                                        std::to_string(branches[k].shear_modulus) + ")");
        if (!(branches[k].relaxation_time > 0))
          throw ContinuumInputError("Branch relaxation times",
                                    "branch " + std::to_string(k + 1) +
                                        ": tau must be positive (got " +
                                        std::to_string(branches[k].relaxation_time) + ")");
      }
    if (bulk_modulus > 0)
      return;
    if (bulk_modulus < 0)
      throw ContinuumInputError("Bulk modulus", "must be positive, or 0 to use the Poisson ratio");
    if (!(poisson_ratio > -1.0) || !(poisson_ratio < 0.5))
      throw ContinuumInputError("Poisson ratio",
                                "must lie in (-1, 0.5) (got " + std::to_string(poisson_ratio) +
                                    "); an incompressible solid has no finite bulk modulus");
    if (!locking_free && poisson_ratio > 0.45)
      throw ContinuumInputError(
          "Poisson ratio",
          "nu = " + std::to_string(poisson_ratio) +
              " with the displacement-only formulation locks; set `Volumetric "
              "integration = reduced` (locking-free) for nu > 0.45");
  }

  namespace
  {
    // Lawson-Hanson active-set non-negative least squares: min |A x - b|, x >= 0.
    Eigen::VectorXd
    nnls(const Eigen::MatrixXd &A, const Eigen::VectorXd &b)
    {
      const Eigen::Index n = A.cols();
      Eigen::VectorXd    x = Eigen::VectorXd::Zero(n);
      std::vector<bool>  passive(n, false);
      const double       tol = 1e-12 * A.norm() * b.norm();
      for (int outer = 0; outer < 3 * n + 10; ++outer)
        {
          const Eigen::VectorXd w    = A.transpose() * (b - A * x);
          Eigen::Index          best = -1;
          double                wmax = tol;
          for (Eigen::Index j = 0; j < n; ++j)
            if (!passive[j] && w[j] > wmax)
              {
                wmax = w[j];
                best = j;
              }
          if (best < 0)
            break;
          passive[best] = true;
          for (int inner = 0; inner < 3 * n + 10; ++inner)
            {
              std::vector<Eigen::Index> idx;
              for (Eigen::Index j = 0; j < n; ++j)
                if (passive[j])
                  idx.push_back(j);
              Eigen::MatrixXd Ap(A.rows(), static_cast<Eigen::Index>(idx.size()));
              for (std::size_t c = 0; c < idx.size(); ++c)
                Ap.col(static_cast<Eigen::Index>(c)) = A.col(idx[c]);
              const Eigen::VectorXd z        = Ap.colPivHouseholderQr().solve(b);
              bool                  feasible = true;
              for (Eigen::Index c = 0; c < z.size(); ++c)
                feasible = feasible && z[c] > 0;
              if (feasible)
                {
                  x.setZero();
                  for (std::size_t c = 0; c < idx.size(); ++c)
                    x[idx[c]] = z[static_cast<Eigen::Index>(c)];
                  break;
                }
              double step = 1.0;
              for (std::size_t c = 0; c < idx.size(); ++c)
                if (z[static_cast<Eigen::Index>(c)] <= 0)
                  step = std::min(step, x[idx[c]] / (x[idx[c]] - z[static_cast<Eigen::Index>(c)]));
              for (std::size_t c = 0; c < idx.size(); ++c)
                {
                  x[idx[c]] += step * (z[static_cast<Eigen::Index>(c)] - x[idx[c]]);
                  if (x[idx[c]] <= 1e-300)
                    {
                      x[idx[c]]       = 0;
                      passive[idx[c]] = false;
                    }
                }
            }
        }
      return x;
    }
  } // namespace

  PronyFit
  fit_prony_series(const std::vector<double> &frequency_hz,
                   const std::vector<double> &storage_modulus,
                   const std::vector<double> &loss_modulus,
                   const double               branches_per_decade,
                   const double               poisson_ratio,
                   const double               min_relaxation_time,
                   const double               fixed_long_term_modulus)
  {
    const std::size_t m = frequency_hz.size();
    if (m < 2 || storage_modulus.size() != m || loss_modulus.size() != m)
      throw ContinuumInputError("Prony data",
                                "needs at least two frequencies with G' and G'' each");
    if (!(branches_per_decade > 0))
      throw ContinuumInputError("Prony branches per decade", "must be positive");
    if (!(min_relaxation_time >= 0 && std::isfinite(min_relaxation_time)))
      throw ContinuumInputError("Prony minimum relaxation time", "must be finite and >= 0");
    const bool fixed = !std::isnan(fixed_long_term_modulus);
    if (fixed && !(fixed_long_term_modulus > 0 && std::isfinite(fixed_long_term_modulus)))
      throw ContinuumInputError("Prony long-term modulus", "a fixed G_inf must be positive");
    double fmin = std::numeric_limits<double>::max(), fmax = 0;
    for (std::size_t i = 0; i < m; ++i)
      {
        if (!(frequency_hz[i] > 0))
          throw ContinuumInputError("Prony data", "frequencies must be positive");
        if (!(std::hypot(storage_modulus[i], loss_modulus[i]) > 0))
          throw ContinuumInputError("Prony data", "|G*| must be positive at every frequency");
        fmin = std::min(fmin, frequency_hz[i]);
        fmax = std::max(fmax, frequency_hz[i]);
      }
    // Relaxation times 1/(2 pi f) over the data range, half a decade beyond each end so that the
    // end points are not fitted by the tail of a single branch.
    const double       lo = std::log10(fmin) - 0.5, hi = std::log10(fmax) + 0.5;
    const unsigned int n_branches =
        std::max(1u, static_cast<unsigned int>(std::ceil((hi - lo) * branches_per_decade)) + 1);
    std::vector<double> tau;
    for (unsigned int k = 0; k < n_branches; ++k)
      {
        const double log_f =
            (n_branches == 1) ? 0.5 * (lo + hi) : lo + (hi - lo) * k / (n_branches - 1);
        const double t = 1.0 / (2.0 * M_PI * std::pow(10.0, log_f));
        if (t >= min_relaxation_time)
          tau.push_back(t);
      }
    // The times cut off below T become one branch at T, the fastest the coupling resolves: the
    // data's high-frequency loss is then met as closely as T allows.
    const auto cut = static_cast<unsigned int>(n_branches - tau.size());
    if (cut > 0 && (tau.empty() || tau.back() > min_relaxation_time))
      tau.push_back(min_relaxation_time);
    // Rows scaled by 1/|G*| so that every decade weighs the same.
    const auto      n_times = static_cast<unsigned int>(tau.size());
    Eigen::MatrixXd A(2 * m, n_times + 1);
    Eigen::VectorXd b(2 * m);
    for (std::size_t i = 0; i < m; ++i)
      {
        const double w     = 2.0 * M_PI * frequency_hz[i];
        const double scale = 1.0 / std::hypot(storage_modulus[i], loss_modulus[i]);
        const auto r1 = static_cast<Eigen::Index>(2 * i), r2 = static_cast<Eigen::Index>(2 * i + 1);
        A(r1, 0) = scale;
        A(r2, 0) = 0;
        for (unsigned int k = 0; k < n_times; ++k)
          {
            const double wt = w * tau[k];
            A(r1, k + 1)    = scale * wt * wt / (1 + wt * wt);
            A(r2, k + 1)    = scale * wt / (1 + wt * wt);
          }
        b[r1] = scale * storage_modulus[i];
        b[r2] = scale * loss_modulus[i];
      }
    Eigen::VectorXd x;
    PronyFit        fit;
    if (fixed)
      {
        // G_inf given: its part of G' leaves the right-hand side, the branches fit the rest.
        x.resize(n_times + 1);
        x[0]            = fixed_long_term_modulus;
        x.tail(n_times) = nnls(A.rightCols(n_times), b - A.col(0) * fixed_long_term_modulus);
        fit.material.long_term_shear_modulus = fixed_long_term_modulus;
      }
    else
      {
        x = nnls(A, b);
        // G_inf must stay positive for a solid; a fit that puts no weight on it gets a floor.
        fit.material.long_term_shear_modulus = std::max(x[0], 1e-6 * x.maxCoeff());
        fit.long_term_modulus_floored        = !(x[0] >= 1e-6 * x.maxCoeff());
      }
    fit.grid_branches            = n_times;
    fit.grid_times_below_minimum = cut;
    fit.material.poisson_ratio   = poisson_ratio;
    for (unsigned int k = 0; k < n_times; ++k)
      if (x[k + 1] > 0)
        fit.material.branches.push_back({x[k + 1], tau[k]});
    double sum = 0;
    for (std::size_t i = 0; i < m; ++i)
      {
        const auto g = fit.material.complex_shear_modulus(2.0 * M_PI * frequency_hz[i]);
        sum += std::norm(g - std::complex<double>(storage_modulus[i], loss_modulus[i])) /
               std::norm(std::complex<double>(storage_modulus[i], loss_modulus[i]));
      }
    fit.relative_rms_error = std::sqrt(sum / m);
    return fit;
  }
} // namespace cellmech::continuum
