#include "continuum/constitutive_law.h"

#include "continuum/solve_failure.h"

#include <cmath>
#include <stdexcept>

namespace cellmech::continuum
{
  using namespace dealii;

  ConstitutiveLaw::ConstitutiveLaw(const Material &material, const bool finite_strain)
      : mat(material)
      , finite(finite_strain)
      , kappa(material.bulk())
  {
  }

  ConstitutiveLaw::SymTensor
  ConstitutiveLaw::strain(const Tensor2 &H) const
  {
    if (!finite)
      return symmetrize(H);
    return symmetrize(H) + 0.5 * symmetrize(transpose(H) * H);
  }

  ConstitutiveLaw::FiniteKinematics
  ConstitutiveLaw::kinematics(const Tensor2 &H) const
  {
    FiniteKinematics k;
    k.F = H;
    for (unsigned int d = 0; d < dim; ++d)
      k.F[d][d] += 1.0;
    const double J = determinant(k.F);
    if (!(J > 0))
      throw SolveFailure("continuum: inverted element (det F <= 0) in the finite-strain solid; "
                         "reduce the load step");
    k.Ci    = invert(symmetrize(transpose(k.F) * k.F));
    k.log_J = std::log(J);
    return k;
  }

  double
  ConstitutiveLaw::lame_lambda() const
  {
    return kappa - 2.0 / 3.0 * mat.long_term_shear_modulus;
  }

  ConstitutiveLaw::SymTensor
  ConstitutiveLaw::neo_hooke_stress(const FiniteKinematics &k) const
  {
    const double G = mat.long_term_shear_modulus;
    return G * (unit_symmetric_tensor<dim>() - k.Ci) + lame_lambda() * k.log_J * k.Ci;
  }

  ConstitutiveLaw::SymTensor
  ConstitutiveLaw::stress_increment(const FiniteKinematics &k,
                                    const SymTensor        &dE,
                                    const double            g_alg) const
  {
    const double  G  = mat.long_term_shear_modulus;
    const double  la = lame_lambda();
    const Tensor2 ci(k.Ci);
    return 2.0 * (G - la * k.log_J) * symmetrize(ci * Tensor2(dE) * ci) + la * (k.Ci * dE) * k.Ci +
           2.0 * (g_alg - G) * deviator(dE);
  }

  ConstitutiveLaw::SymTensor
  ConstitutiveLaw::residual_stress(const Tensor2                &H,
                                   const std::vector<SymTensor> &q,
                                   const bool                    volumetric,
                                   FiniteKinematics             *kin) const
  {
    const SymTensor eps = strain(H);
    const SymTensor dev = deviator(eps);
    SymTensor       s   = finite ? SymTensor() : SymTensor(2.0 * mat.long_term_shear_modulus * dev);
    for (unsigned int k = 0; k < n_branches(); ++k)
      s += 2.0 * mat.branches[k].shear_modulus * (dev - q[k]);
    if (finite)
      {
        *kin = kinematics(H);
        s += neo_hooke_stress(*kin);
        return s;
      }
    if (volumetric)
      s += kappa * trace(eps) * unit_symmetric_tensor<dim>();
    return s;
  }

  ConstitutiveLaw::SymTensor
  ConstitutiveLaw::piola_kirchhoff_2(const FiniteKinematics       &k,
                                     const Tensor2                &H,
                                     const std::vector<SymTensor> &q) const
  {
    const SymTensor dev = deviator(strain(H));
    SymTensor       S   = neo_hooke_stress(k);
    for (unsigned int b = 0; b < n_branches(); ++b)
      S += 2.0 * mat.branches[b].shear_modulus * (dev - q[b]);
    return S;
  }

  ConstitutiveLaw::SymTensor
  ConstitutiveLaw::cauchy_stress(const Tensor2 &H, const std::vector<SymTensor> &q) const
  {
    const SymTensor dev = deviator(strain(H));
    SymTensor       s;
    for (unsigned int k = 0; k < n_branches(); ++k)
      s += 2.0 * mat.branches[k].shear_modulus * (dev - q[k]);
    if (!finite)
      return s + 2.0 * mat.long_term_shear_modulus * dev +
             kappa * trace(symmetrize(H)) * unit_symmetric_tensor<dim>();
    const FiniteKinematics k = kinematics(H);
    s += neo_hooke_stress(k);
    return symmetrize(k.F * Tensor2(s) * transpose(k.F)) / std::exp(k.log_J);
  }
} // namespace cellmech::continuum
