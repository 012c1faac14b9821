// A volume constraint the solid shares with another body (ViscoelasticSolid::set_volume_coupling):
// the weighted reference boundary gives the solid's part of the enclosed volume, linear in u;
// its pressure loads the boundary, and the rank-one stiffness (k / V0) l l^T of that load joins
// each Newton solve through Sherman-Morrison, so that the sparse matrix, its factorisation or
// its AMG hierarchy stay what they are without it.
#include "continuum/solid_state.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <stdexcept>

namespace cellmech::continuum
{
  using namespace dealii;

  void
  ViscoelasticSolid::Impl::build_volume_load()
  {
    FEFaceValues<dim>                    ffv(mapping,
                          fe,
                          face_quadrature,
                          update_values | update_gradients | update_quadrature_points |
                              update_normal_vectors | update_JxW_values);
    const unsigned int                   n = fe.n_dofs_per_cell();
    Vector<double>                       local(n);
    std::vector<types::global_dof_index> dofs(n);
    const Point<dim>                     o = to_point(volume.origin);
    volume.load.reinit(owned, comm);
    double part = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          local     = 0;
          bool used = false;
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                ffv.reinit(cell, f);
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  {
                    const Point<dim> &X = ffv.quadrature_point(q);
                    const double      w = volume.weight ? volume.weight(to_vec(X)) : 1.0;
                    if (w == 0)
                      continue;
                    const Tensor<1, dim> N = ffv.normal_vector(q);
                    const Tensor<1, dim> r = X - o;
                    part += w * (r * N) * ffv.JxW(q) / 3;
                    // The first variation of int w (x - o) . n da / 3 with Nanson's
                    // d(n da) = (div u I - grad u^T) N dA: exact for any weight, so a rigid
                    // rotation about o changes nothing and a translation t changes V_s by
                    // t . int w N dA / 3 (only a closed surface of weight one gives int u . N).
                    for (unsigned int i = 0; i < n; ++i)
                      {
                        const Tensor<2, dim> G = ffv[disp].gradient(i, q);
                        local(i) += w *
                                    (ffv[disp].value(i, q) * N + trace(G) * (r * N) - N * (G * r)) *
                                    ffv.JxW(q) / 3;
                      }
                    used = true;
                  }
              }
          if (!used)
            continue;
          cell->get_dof_indices(dofs);
          // Condensed as the residual is: hanging dofs pass their share to their masters, the
          // clamped rows stay zero (a clamped face's volume does not change).
          homogeneous.distribute_local_to_global(local, dofs, volume.load);
        }
    volume.load.compress(VectorOperation::add);
    volume.reference_part = Utilities::MPI::sum(part, comm);
    volume.response.reinit(owned, comm);
    volume.built_for = 0;
  }

  double
  ViscoelasticSolid::Impl::volume_pressure(const MPIVector &u) const
  {
    const double V = volume.other + volume.reference_part + (volume.load * u);
    return volume.stiffness * (V - volume.target) / volume.target;
  }

  unsigned int
  ViscoelasticSolid::Impl::solve_displacement(MPIVector &x, const MPIVector &b)
  {
    unsigned int iterations = linear_solver.solve(system_matrix, x, b);
    if (!volume.active())
      return iterations;
    if (volume.built_for != matrix_builds)
      {
        volume.response = 0;
        iterations += linear_solver.solve(system_matrix, volume.response, volume.load);
        volume.built_for = matrix_builds;
      }
    // (J + s l l^T)^-1 b = J^-1 b - J^-1 l (s l . J^-1 b) / (1 + s l . J^-1 l), s = k / V0.
    const double s = volume.stiffness / volume.target;
    x.add(-s * (volume.load * x) / (1 + s * (volume.load * volume.response)), volume.response);
    return iterations;
  }

  void
  ViscoelasticSolid::set_volume_coupling(std::function<double(const Vec3 &)> weight,
                                         const Vec3                         &origin,
                                         const double                        stiffness)
  {
    if (!(stiffness >= 0))
      throw std::invalid_argument("continuum: a volume coupling's stiffness must not be negative");
    if (impl->dof_handler.n_dofs() == 0)
      throw std::logic_error("continuum: set_volume_coupling before setup()");
    impl->volume           = {};
    impl->volume.weight    = std::move(weight);
    impl->volume.origin    = origin;
    impl->volume.stiffness = stiffness;
    impl->build_volume_load();
    impl->loads_changed = true;
  }

  void
  ViscoelasticSolid::set_volume_coupling_state(const double other_volume,
                                               const double target_volume)
  {
    if (!(target_volume >= 0))
      throw std::invalid_argument("continuum: a volume coupling's target volume must not be "
                                  "negative");
    impl->volume.other  = other_volume;
    impl->volume.target = target_volume;
    impl->loads_changed = true;
  }

  std::pair<double, double>
  ViscoelasticSolid::coupled_volume() const
  {
    if (impl->volume.load.size() == 0)
      return {0.0, 0.0};
    return {impl->volume.reference_part + (impl->volume.load * impl->y.block(0)),
            impl->volume.load * impl->ydot.block(0)};
  }

  double
  ViscoelasticSolid::coupled_volume_pressure() const
  {
    return impl->volume.active() ? impl->volume_pressure(impl->y.block(0)) : 0.0;
  }
} // namespace cellmech::continuum
