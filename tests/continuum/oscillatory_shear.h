#pragma once
// The oscillatory simple-shear test of the continuum tests: homogeneous shear u = gamma(t) z e_x,
// gamma = gamma0 sin(omega t), imposed on the whole boundary of the block of `p` (exact in space
// on Q1), the shear stress the reaction on the top face (boundary 5) of a unit cross-section,
// fitted over three periods after `t_skip` with the rheology cases' sinusoid fit.
#include "cases/analysis/sinusoid_fit.h"
#include "continuum/viscoelastic_solid.h"

#include <mpi.h>

#include <cmath>
#include <vector>

namespace cellmech::continuum::testing
{
  inline analysis::ComplexModulus
  oscillatory_shear_modulus(const Parameters &p,
                            const double      omega,
                            const double      gamma0,
                            const double      t_skip)
  {
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    for (unsigned int b = 0; b < 6; ++b)
      solid.add_dirichlet(b, {true, true, true}, [=](const Vec3 &x, double t) {
        return Vec3{gamma0 * std::sin(omega * t) * x[2], 0, 0};
      });
    solid.setup();
    const double period = 2 * M_PI / omega;
    solid.advance_to(t_skip);
    std::vector<double> t, stress;
    solid.advance_to(t_skip + 3 * period, period / 40, [&](double time) {
      t.push_back(time);
      stress.push_back(solid.boundary_reaction(5)[0]);
    });
    return analysis::complex_modulus(analysis::fit_sinusoid(t, stress, omega), gamma0);
  }
} // namespace cellmech::continuum::testing
