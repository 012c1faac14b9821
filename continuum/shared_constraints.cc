// Constraints the solid shares with another body (set_volume_coupling, set_area_coupling): the
// weighted reference boundary gives the solid's part of the cell's enclosed volume or of its
// membrane's area, linear in u; its conjugate (pressure, tension) loads the boundary, and the
// rank-one stiffness (k / M0) l l^T of each joins every Newton solve through the Woodbury
// formula, so that the sparse matrix, its factorisation or its AMG hierarchy stay what they are
// without them.
#include "continuum/solid_state.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <Eigen/Dense>

#include <array>
#include <stdexcept>

namespace cellmech::continuum
{
  using namespace dealii;

  void
  ViscoelasticSolid::Impl::build_boundary_load(SharedConstraint &c, const BoundaryIntegrand &f)
  {
    FEFaceValues<dim>  ffv(mapping,
                          fe,
                          face_quadrature,
                          update_values | update_gradients | update_quadrature_points |
                              update_normal_vectors | update_JxW_values);
    const unsigned int n = fe.n_dofs_per_cell();
    // Under nodal_force weighting the load is the unweighted first variation, weighted node by
    // node once condensed (as the bulk's forces are); the measure keeps the weight inside the
    // integral, so that the two halves' measures still add up to the whole surface's.
    const bool                           by_node = node_weight && c.weight;
    Vector<double>                       local(n), unweighted(by_node ? n : 0), shape_part(n);
    std::vector<types::global_dof_index> dofs(n);
    c.measure.reinit(owned, comm);
    if (by_node)
      c.load.reinit(owned, comm);
    double part = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          local = 0;
          if (by_node)
            unweighted = 0;
          bool used = false;
          for (const unsigned int face : cell->face_indices())
            if (cell->face(face)->at_boundary())
              {
                ffv.reinit(cell, face);
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  {
                    const double w = c.weight ? c.weight(to_vec(ffv.quadrature_point(q))) : 1.0;
                    if (w == 0 && !by_node)
                      continue;
                    const double integrand = f(ffv, q, shape_part);
                    part += w * integrand * ffv.JxW(q);
                    local.add(w * ffv.JxW(q), shape_part);
                    if (by_node)
                      unweighted.add(ffv.JxW(q), shape_part);
                    used = true;
                  }
              }
          if (!used)
            continue;
          cell->get_dof_indices(dofs);
          // Condensed as the residual is: hanging dofs pass their share to their masters, the
          // clamped rows stay zero (a clamped face does not move).
          homogeneous.distribute_local_to_global(local, dofs, c.measure);
          if (by_node)
            homogeneous.distribute_local_to_global(unweighted, dofs, c.load);
        }
    c.measure.compress(VectorOperation::add);
    if (by_node)
      {
        c.load.compress(VectorOperation::add);
        c.load.scale(*nodal_values(c.weight, "shared constraint weight"));
      }
    else
      c.load = c.measure;
    c.reference_part = Utilities::MPI::sum(part, comm);
    c.response.reinit(owned, comm);
    c.built_for = 0;
  }

  void
  ViscoelasticSolid::Impl::build_volume_load()
  {
    const Point<dim> o = to_point(volume.origin);
    build_boundary_load(
        volume,
        [this, &o](const FEFaceValues<dim> &ffv, const unsigned int q, Vector<double> &shape_part) {
          const Tensor<1, dim> N = ffv.normal_vector(q);
          const Tensor<1, dim> r = ffv.quadrature_point(q) - o;
          // The first variation of int w (x - o) . n da / 3 with Nanson's
          // d(n da) = (div u I - grad u^T) N dA: exact for any weight, so a
          // rigid rotation about o changes nothing and a translation t changes
          // V_s by t . int w N dA / 3 (only a closed surface of weight one gives
          // int u . N).
          for (unsigned int i = 0; i < shape_part.size(); ++i)
            {
              const Tensor<2, dim> G = ffv[disp].gradient(i, q);
              shape_part(i) = (ffv[disp].value(i, q) * N + trace(G) * (r * N) - N * (G * r)) / 3;
            }
          return (r * N) / 3;
        });
  }

  void
  ViscoelasticSolid::Impl::build_area_load()
  {
    build_boundary_load(
        area,
        [this](const FEFaceValues<dim> &ffv, const unsigned int q, Vector<double> &shape_part) {
          const Tensor<1, dim> N = ffv.normal_vector(q);
          // da = J_s dA with J_s = 1 + div_s u to first order, div_s u = div u - N . (grad u N):
          // the tangential divergence, so that a motion normal to a flat face changes nothing
          // and a uniform dilation e changes the area by 2 e.
          for (unsigned int i = 0; i < shape_part.size(); ++i)
            {
              const Tensor<2, dim> G = ffv[disp].gradient(i, q);
              shape_part(i)          = trace(G) - N * (G * N);
            }
          return 1.0;
        });
  }

  void
  ViscoelasticSolid::Impl::add_shared_constraint_loads(MPIVector       &v,
                                                       const MPIVector &u,
                                                       const double     sign) const
  {
    for (const SharedConstraint *c : {&volume, &area})
      if (c->active())
        v.add(-sign * c->conjugate(u), c->load);
  }

  unsigned int
  ViscoelasticSolid::Impl::solve_displacement(MPIVector &x, const MPIVector &b)
  {
    unsigned int                      iterations = linear_solver.solve(system_matrix, x, b);
    std::array<SharedConstraint *, 2> active{};
    int                               m = 0;
    for (SharedConstraint *c : {&volume, &area})
      if (c->active())
        active[m++] = c;
    if (m == 0)
      return iterations;
    for (int a = 0; a < m; ++a)
      if (active[a]->built_for != matrix_builds)
        {
          active[a]->response = 0;
          iterations += linear_solver.solve(system_matrix, active[a]->response, active[a]->load);
          active[a]->built_for = matrix_builds;
        }
    // (J + B S L^T)^-1 b = x - Z (S^-1 + L^T Z)^-1 L^T x with x = J^-1 b, Z = J^-1 B,
    // S = diag(k_c / M0_c), B the loads and L the measures' variations (B = L but under
    // nodal_force weighting): a system of one or two unknowns.
    Eigen::Matrix2d capacitance = Eigen::Matrix2d::Identity();
    Eigen::Vector2d projected   = Eigen::Vector2d::Zero();
    for (int a = 0; a < m; ++a)
      {
        capacitance(a, a) = active[a]->target / active[a]->stiffness;
        for (int c = 0; c < m; ++c)
          capacitance(a, c) += active[a]->measure * active[c]->response;
        projected(a) = active[a]->measure * x;
      }
    const Eigen::Vector2d y = m == 1 ? Eigen::Vector2d(projected(0) / capacitance(0, 0), 0)
                                     : Eigen::Vector2d(capacitance.partialPivLu().solve(projected));
    for (int a = 0; a < m; ++a)
      x.add(-y(a), active[a]->response);
    return iterations;
  }

  namespace
  {
    /// A fresh constraint of `weight` and `stiffness` (named `what` in errors).
    SharedConstraint
    new_constraint(const bool                          set_up,
                   std::function<double(const Vec3 &)> weight,
                   const double                        stiffness,
                   const std::string                  &what)
    {
      if (!(stiffness >= 0))
        throw std::invalid_argument("continuum: a " + what +
                                    " coupling's stiffness must not be negative");
      if (!set_up)
        throw std::logic_error("continuum: a " + what + " coupling set before setup()");
      SharedConstraint c;
      c.weight    = std::move(weight);
      c.stiffness = stiffness;
      return c;
    }

    void
    set_state(SharedConstraint  &c,
              const double       other_part,
              const double       target,
              const std::string &what)
    {
      if (!(target >= 0))
        throw std::invalid_argument("continuum: a " + what +
                                    " coupling's target must not be negative");
      c.other  = other_part;
      c.target = target;
    }

    std::pair<double, double>
    part_and_rate(const SharedConstraint &c, const MPIVector &u, const MPIVector &u_dot)
    {
      if (c.measure.size() == 0)
        return {0.0, 0.0};
      return {c.reference_part + (c.measure * u), c.measure * u_dot};
    }
  } // namespace

  void
  ViscoelasticSolid::set_volume_coupling(std::function<double(const Vec3 &)> weight,
                                         const Vec3                         &origin,
                                         const double                        stiffness)
  {
    impl->volume =
        new_constraint(impl->dof_handler.n_dofs() > 0, std::move(weight), stiffness, "volume");
    impl->volume.origin = origin;
    impl->build_volume_load();
    impl->loads_changed = true;
  }

  void
  ViscoelasticSolid::set_volume_coupling_state(const double other_volume,
                                               const double target_volume)
  {
    set_state(impl->volume, other_volume, target_volume, "volume");
    impl->loads_changed = true;
  }

  std::pair<double, double>
  ViscoelasticSolid::coupled_volume() const
  {
    return part_and_rate(impl->volume, impl->y.block(0), impl->ydot.block(0));
  }

  double
  ViscoelasticSolid::coupled_volume_pressure() const
  {
    return impl->volume.active() ? impl->volume.conjugate(impl->y.block(0)) : 0.0;
  }

  void
  ViscoelasticSolid::set_area_coupling(std::function<double(const Vec3 &)> weight,
                                       const double                        stiffness)
  {
    impl->area =
        new_constraint(impl->dof_handler.n_dofs() > 0, std::move(weight), stiffness, "area");
    impl->build_area_load();
    impl->loads_changed = true;
  }

  void
  ViscoelasticSolid::set_area_coupling_state(const double other_area, const double target_area)
  {
    set_state(impl->area, other_area, target_area, "area");
    impl->loads_changed = true;
  }

  std::pair<double, double>
  ViscoelasticSolid::coupled_area() const
  {
    return part_and_rate(impl->area, impl->y.block(0), impl->ydot.block(0));
  }

  double
  ViscoelasticSolid::coupled_area_tension() const
  {
    return impl->area.active() ? impl->area.conjugate(impl->y.block(0)) : 0.0;
  }
} // namespace cellmech::continuum
