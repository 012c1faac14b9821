#pragma once
// The generalized Maxwell material at one quadrature point (step-44 style): strain measures,
// stresses and the algorithmic tangent for small strain or total Lagrangian finite strain. The
// branch strains q_k are passed in; where they are stored is the solver's business.
#include "continuum/material.h"

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <vector>

namespace cellmech::continuum
{
  class ConstitutiveLaw
  {
  public:
    static constexpr int dim = 3;
    using SymTensor          = dealii::SymmetricTensor<2, dim>;
    using Tensor2            = dealii::Tensor<2, dim>;

    ConstitutiveLaw(const Material &material, bool finite_strain);

    /// Finite strain at one point: F, C^-1, ln J.
    struct FiniteKinematics
    {
      Tensor2   F;
      SymTensor Ci;
      double    log_J = 0;
    };

    bool
    finite_strain() const
    {
      return finite;
    }
    unsigned int
    n_branches() const
    {
      return static_cast<unsigned int>(mat.branches.size());
    }
    const Material &
    material() const
    {
      return mat;
    }
    double
    bulk_modulus() const
    {
      return kappa;
    }

    /// The strain that drives the branches: eps = sym(H) (small) or the Green-Lagrange strain
    /// E = sym(H) + H^T H / 2 (finite), H = grad u.
    SymTensor
    strain(const Tensor2 &H) const;
    /// Throws on det F <= 0: an inverted element is a failed load step, not a material state.
    FiniteKinematics
    kinematics(const Tensor2 &H) const;
    /// Neo-Hookean S = G_inf (I - C^-1) + lambda ln J C^-1 (small-strain limit: K tr eps I +
    /// 2 G_inf dev eps).
    SymTensor
    neo_hooke_stress(const FiniteKinematics &k) const;
    /// dS for a Green-Lagrange increment dE with the branch strains eliminated (algorithmic shear
    /// modulus g_alg): 2 (G - lambda ln J) C^-1 dE C^-1 + lambda (C^-1 : dE) C^-1
    /// + 2 (g_alg - G) dev dE.
    SymTensor
    stress_increment(const FiniteKinematics &k, const SymTensor &dE, double g_alg) const;
    /// What the residual integrates: sigma (small strain; the volumetric part only with
    /// `volumetric`, reduced integration adds it elsewhere) or S (finite strain, with `kin` set).
    SymTensor
    residual_stress(const Tensor2                &H,
                    const std::vector<SymTensor> &q,
                    bool                          volumetric,
                    FiniteKinematics             *kin) const;
    /// Second Piola-Kirchhoff stress (finite strain) for the branch strains q.
    SymTensor
    piola_kirchhoff_2(const FiniteKinematics       &k,
                      const Tensor2                &H,
                      const std::vector<SymTensor> &q) const;
    /// Cauchy stress from grad u and the branch strains (small strain: sigma itself).
    SymTensor
    cauchy_stress(const Tensor2 &H, const std::vector<SymTensor> &q) const;
    /// Rate of the branch strain k: (dev strain - q_k) / tau_k.
    SymTensor
    branch_rate(unsigned int k, const SymTensor &dev_strain, const SymTensor &q_k) const
    {
      return (dev_strain - q_k) / mat.branches[k].relaxation_time;
    }
    /// G_inf + sum G_k alpha tau_k / (1 + alpha tau_k).
    double
    algorithmic_shear_modulus(const double alpha) const
    {
      return mat.algorithmic_shear_modulus(alpha);
    }

  private:
    double
    lame_lambda() const;

    Material mat;
    bool     finite;
    double   kappa;
  };
} // namespace cellmech::continuum
