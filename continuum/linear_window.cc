// The backward-Euler window of a linear solid (small strain, no contact, no tractions or body
// force, Dirichlet values zero) without assembly loops through FEValues.
//
// With q_k^{n+1} = (q_k^n + (h / tau_k) dev eps(u^{n+1})) / (1 + h / tau_k) eliminated, the
// window is one linear system for u^{n+1}:
//   J u^{n+1} = f + sum_k c_k H_k(q^n),   c_k = 2 G_k / (1 + h / tau_k),
// where J = K_vol + G_alg(1/h) K_dev + K_surf + springs is the Newton matrix the solid already
// keeps (and factorises once per window length), f the point loads and the springs' anchors,
// and H_k(q) = C^T int w B^T q_k the load of the branch strains. The step is written as an
// increment, J du = f + sum c_k H_k - J u^n, so the constrained rows stay those of the Newton
// solves. One sweep over the cells then updates q and, in the same pass, the H_k of the new q
// for the next window: per window one matrix-vector product, one solve and one sweep, with the
// shape gradients, weights and index maps of every cell computed once (the sweep is about the
// cost of one residual without its mapping and lookups).
#include "continuum/solid_state.h"

#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <cmath>

namespace cellmech::continuum
{
  using namespace dealii;

  namespace
  {
    // A quadrature point's symmetric tensors by raw entry: xx, yy, zz, xy, xz, yz; the double
    // contraction counts the off-diagonal entries twice.
    constexpr double contraction_weight[6] = {1, 1, 1, 2, 2, 2};

    bool
    same_values(const BlockVector &a, const BlockVector &b)
    {
      for (unsigned int blk = 0; blk < a.n_blocks(); ++blk)
        {
          const auto &va = a.block(blk).trilinos_vector();
          const auto &vb = b.block(blk).trilinos_vector();
          if (va.MyLength() != vb.MyLength())
            return false;
          if (!std::equal(va[0], va[0] + va.MyLength(), vb[0]))
            return false;
        }
      return true;
    }
  } // namespace

  bool
  ViscoelasticSolid::Impl::linear_window_applies() const
  {
    return !prm.discretization.finite_strain && !has_contact() && tractions.empty() &&
           !body_force && constant_dirichlet() && !inhomogeneous_dirichlet && n_branches > 0;
  }

  void
  ViscoelasticSolid::Impl::build_linear_window_cache()
  {
    linear_cache                 = std::make_unique<LinearWindowCache>();
    auto &cache                  = *linear_cache;
    cache.stiffness_version      = stiffness_version;
    cache.n                      = fe.n_dofs_per_cell();
    cache.nq                     = quadrature.size();
    const unsigned int n         = cache.n;
    const unsigned int nq        = cache.nq;
    const auto        &ghost_map = ghost_a.trilinos_vector().Map();
    const auto        &q_map     = y.block(1).trilinos_vector().Map();
    FEValues<dim>      fv(mapping, fe, quadrature, update_gradients | update_JxW_values);
    std::vector<types::global_dof_index> dofs(n);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          cell->get_dof_indices(dofs);
          for (const auto d : dofs)
            {
              cache.dofs.push_back(d);
              cache.u_lid.push_back(ghost_map.LID(static_cast<int>(d)));
            }
          const auto   hist = history.get_data(cell);
          const double w    = assembly_weight(cell);
          for (unsigned int q = 0; q < nq; ++q)
            {
              cache.q_lid.push_back(q_map.LID(static_cast<int>(hist[q]->first)));
              cache.jxw_w.push_back(fv.JxW(q) * w);
              for (unsigned int c = 0; c < 6; ++c)
                for (unsigned int i = 0; i < n; ++i)
                  cache.bsym.push_back(fv[disp].symmetric_gradient(i, q).access_raw_entry(c));
            }
        }
    cache.history_load.assign(n_branches, MPIVector(owned, comm));
  }

  // One pass over the cells: with `u_new` (ghosted) the branch strains of y advance over a
  // window of length h (and ydot's get their rates); without, they stay. Either way the H_k of
  // the resulting q are summed.
  void
  ViscoelasticSolid::Impl::linear_window_sweep(const MPIVector *u_new, const double h)
  {
    auto               &cache = *linear_cache;
    const unsigned int  n     = cache.n;
    const unsigned int  nq    = cache.nq;
    const auto         &mat   = prm.material;
    double             *q     = y.block(1).trilinos_vector()[0];
    double             *qdot  = ydot.block(1).trilinos_vector()[0];
    const double       *u     = u_new ? u_new->trilinos_vector()[0] : nullptr;
    std::vector<double> relax(n_branches), gain(n_branches);
    for (unsigned int k = 0; k < n_branches; ++k)
      {
        const double r = h / mat.branches[k].relaxation_time;
        relax[k]       = 1.0 / (1.0 + r);
        gain[k]        = r / (1.0 + r);
      }
    for (auto &H : cache.history_load)
      H = 0;
    std::vector<Vector<double>>          local(n_branches, Vector<double>(n));
    std::vector<double>                  u_cell(n);
    std::vector<types::global_dof_index> dofs(n);
    const std::size_t                    n_cells = cache.dofs.size() / n;
    for (std::size_t cell = 0; cell < n_cells; ++cell)
      {
        if (u)
          for (unsigned int i = 0; i < n; ++i)
            u_cell[i] = u[cache.u_lid[cell * n + i]];
        for (auto &l : local)
          l = 0;
        for (unsigned int p = 0; p < nq; ++p)
          {
            const std::size_t point = cell * nq + p;
            const double     *B     = &cache.bsym[point * 6 * n];
            double            dev[6];
            if (u)
              {
                for (unsigned int c = 0; c < 6; ++c)
                  {
                    double e = 0;
                    for (unsigned int i = 0; i < n; ++i)
                      e += B[c * n + i] * u_cell[i];
                    dev[c] = e;
                  }
                const double mean = (dev[0] + dev[1] + dev[2]) / 3.0;
                for (unsigned int c = 0; c < 3; ++c)
                  dev[c] -= mean;
              }
            for (unsigned int k = 0; k < n_branches; ++k)
              {
                const int lid = cache.q_lid[point] + static_cast<int>(6 * k);
                double    qk[6];
                for (unsigned int c = 0; c < 6; ++c)
                  {
                    qk[c] = q[lid + c];
                    if (u)
                      {
                        const double q_new = relax[k] * qk[c] + gain[k] * dev[c];
                        qdot[lid + c]      = (q_new - qk[c]) / h;
                        q[lid + c] = qk[c] = q_new;
                      }
                  }
                const double s = cache.jxw_w[point];
                for (unsigned int c = 0; c < 6; ++c)
                  {
                    const double weighted = s * contraction_weight[c] * qk[c];
                    for (unsigned int i = 0; i < n; ++i)
                      local[k](i) += B[c * n + i] * weighted;
                  }
              }
          }
        std::copy(cache.dofs.begin() + cell * n, cache.dofs.begin() + (cell + 1) * n, dofs.begin());
        for (unsigned int k = 0; k < n_branches; ++k)
          homogeneous.distribute_local_to_global(local[k], dofs, cache.history_load[k]);
      }
    for (auto &H : cache.history_load)
      {
        H.compress(VectorOperation::add);
        weigh_nodal_forces(H);
      }
    if (cache.seen.n_blocks() != y.n_blocks())
      cache.seen.reinit(partitioning, comm);
    cache.seen          = y;
    cache.history_valid = true;
  }

  void
  ViscoelasticSolid::Impl::linear_window(const double dt)
  {
    const double a = 1.0 / dt;
    if (!linear_cache || linear_cache->stiffness_version != stiffness_version)
      build_linear_window_cache();
    auto &cache = *linear_cache;
    // The H_k of the last sweep serve if nothing changed the state since (a checkpoint read,
    // an interpolation, an advance_to, a window of the general path).
    if (!cache.history_valid || !same_values(cache.seen, y))
      linear_window_sweep(nullptr, dt);

    const double t_end = t_now + dt;
    setup_jacobian(t_end, y, a);
    MPIVector rhs(owned, comm), du(owned, comm);
    system_matrix.vmult(rhs, y.block(0));
    rhs *= -1.0;
    rhs += point_load;
    if (!spring_points.empty())
      {
        // The springs' residual at u = 0 is minus their anchors' load.
        MPIVector anchors_load(owned, comm);
        ghost_a = 0;
        add_spring_residual(anchors_load);
        rhs -= anchors_load;
      }
    for (unsigned int k = 0; k < n_branches; ++k)
      {
        const auto &branch = prm.material.branches[k];
        rhs.add(2.0 * branch.shear_modulus / (1.0 + dt / branch.relaxation_time),
                cache.history_load[k]);
      }
    add_shared_constraint_loads(rhs, y.block(0));
    for (const auto i : owned_constrained)
      rhs[i] = 0;
    rhs.compress(VectorOperation::insert);
    stats.linear_iterations.push_back(solve_displacement(du, rhs));
    homogeneous.distribute(du);

    y.block(0) += du;
    ydot.block(0) = du;
    ydot.block(0) *= a;
    ghost_a = y.block(0);
    linear_window_sweep(&ghost_a, dt);
    t_now = t_end;
    ++stats.time_steps;
  }
} // namespace cellmech::continuum
