// Residual F(t, y, y') and Newton systems of the DAE (see viscoelastic_solid.h): the stress
// integrals, the surface loads and penalty contacts, the finite-strain tangent and the exact
// elimination of the viscous strains from the Newton matrix.
#include "continuum/solid_state.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace cellmech::continuum
{
  using namespace dealii;

  std::vector<SymTensor>
  ViscoelasticSolid::Impl::branch_strains(const Triangulation<dim>::cell_iterator &cell,
                                          const unsigned int                       q) const
  {
    if (n_branches == 0)
      return std::vector<SymTensor>();
    return branch_strains(y, history.get_data(cell), q);
  }

  namespace
  {
    /// Cell contributions to forces that are weighted node by node once assembled and condensed
    /// (nodal_force: the bulk's by the material weight, the surface membrane's by its own), so
    /// that a hanging node's rows reach the nodes that constrain it unweighted and an affine
    /// field stays in equilibrium wherever the weight varies. Kept apart from the cell's other
    /// contributions while the cells are assembled; without a weight they go into the shared cell
    /// vector and nothing is kept apart.
    class NodallyWeightedPart
    {
    public:
      NodallyWeightedPart(const MPIVector *w,
                          Vector<double>  &shared,
                          const IndexSet  &owned,
                          const MPI_Comm   comm)
          : weight(w)
          , own(w ? shared.size() : 0)
          , cell_vector(w ? own : shared)
      {
        if (weight)
          assembled = std::make_unique<MPIVector>(owned, comm);
      }
      /// Where a cell's contributions go.
      Vector<double> &
      local()
      {
        return cell_vector;
      }
      void
      start_cell()
      {
        if (weight)
          own = 0;
      }
      /// The cell's contributions, condensed by `constraints` (or added as they are).
      void
      finish_cell(const AffineConstraints<double>            *constraints,
                  const std::vector<types::global_dof_index> &dofs)
      {
        if (!weight)
          return;
        if (constraints)
          constraints->distribute_local_to_global(own, dofs, *assembled);
        else
          assembled->add(dofs, own);
      }
      /// target += w (.) the assembled part.
      void
      add_weighted_to(MPIVector &target)
      {
        if (!weight)
          return;
        assembled->compress(VectorOperation::add);
        assembled->scale(*weight);
        target += *assembled;
      }

    private:
      const MPIVector           *weight;
      Vector<double>             own;
      Vector<double>            &cell_vector;
      std::unique_ptr<MPIVector> assembled;
    };

    // The linear surface stress of the membrane for the displacement gradient g at a point with
    // reference normal n: eps_s = P sym(g) P, sigma_s = 2 mu_s dev_s eps_s + K_s tr(eps_s) P with
    // the 2D deviator dev_s e = e - tr(e) P / 2. It is tangential (sigma_s n = 0), so
    // sigma_s : grad phi equals sigma_s : grad_s phi (grad_s = grad P): the bulk shape gradients
    // serve as surface gradients without projecting them.
    SymTensor
    surface_stress(const Tensor<2, dim> &g, const Tensor<1, dim> &n, const SurfaceMembrane &m)
    {
      const SymTensor      P     = unit_symmetric_tensor<dim>() - symmetrize(outer_product(n, n));
      const Tensor<2, dim> Pt    = P;
      const SymTensor      eps_s = symmetrize(Pt * Tensor<2, dim>(symmetrize(g)) * Pt);
      const double         tr    = trace(eps_s);
      return 2.0 * m.shear_modulus * (eps_s - 0.5 * tr * P) + m.area_modulus * tr * P;
    }

    double
    membrane_weight(const SurfaceMembrane &m, const Point<dim> &X)
    {
      if (!m.weight)
        return 1.0;
      const double w = m.weight({X[0], X[1], X[2]});
      // A negative weight would make the membrane an energy source (an indefinite matrix).
      if (!(w >= 0) || !std::isfinite(w))
        throw std::invalid_argument("continuum: surface membrane weight " + std::to_string(w) +
                                    "; it must be finite and >= 0");
      return w;
    }
  } // namespace

  void
  ViscoelasticSolid::Impl::membrane_forces(const FEFaceValues<dim>           &ffv,
                                           const std::vector<Tensor<2, dim>> &grad,
                                           const double                       sign,
                                           Vector<double>                    &local) const
  {
    const unsigned int n = fe.n_dofs_per_cell();
    for (unsigned int q = 0; q < ffv.n_quadrature_points; ++q)
      {
        const double w =
            membrane_node_weight ? 1.0 : membrane_weight(membrane, ffv.quadrature_point(q));
        // Skipped, not multiplied: a zero weight leaves every result bit for bit as without.
        if (w == 0)
          continue;
        const SymTensor s =
            (sign * w * ffv.JxW(q)) * surface_stress(grad[q], ffv.normal_vector(q), membrane);
        for (unsigned int i = 0; i < n; ++i)
          local(i) += ffv[disp].symmetric_gradient(i, q) * s;
      }
  }

  // The membrane is linear in u: its stiffness is assembled once per stiffness change and added
  // to every Newton matrix, as K_vol and K_dev are.
  void
  ViscoelasticSolid::Impl::assemble_membrane_matrix()
  {
    membrane_node_weight.reset();
    if (!membrane.enabled)
      return;
    // Under nodal_force weighting the membrane is weighted as the bulk is: assembled unweighted,
    // its rows (forces) times the weight at their node.
    if (node_weight && membrane.weight)
      membrane_node_weight = nodal_values(membrane.weight, "surface membrane weight");
    if (K_surf.m() == 0)
      K_surf.reinit(K_vol);
    K_surf = 0;
    FEFaceValues<dim>                    ffv(mapping,
                          fe,
                          face_quadrature,
                          update_gradients | update_quadrature_points | update_normal_vectors |
                              update_JxW_values);
    const unsigned int                   n = fe.n_dofs_per_cell();
    FullMatrix<double>                   km(n, n);
    std::vector<types::global_dof_index> dofs(n);
    std::vector<SymTensor>               s(n);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          km        = 0;
          bool used = false;
          for (const unsigned int f : cell->face_indices())
            if (membrane_face(cell, f))
              {
                ffv.reinit(cell, f);
                used = true;
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  {
                    const double w = membrane_node_weight
                                         ? 1.0
                                         : membrane_weight(membrane, ffv.quadrature_point(q));
                    if (w == 0)
                      continue;
                    for (unsigned int j = 0; j < n; ++j)
                      s[j] =
                          (w * ffv.JxW(q)) *
                          surface_stress(ffv[disp].gradient(j, q), ffv.normal_vector(q), membrane);
                    for (unsigned int i = 0; i < n; ++i)
                      {
                        const SymTensor ei = ffv[disp].symmetric_gradient(i, q);
                        for (unsigned int j = 0; j < n; ++j)
                          km(i, j) += ei * s[j];
                      }
                  }
              }
          if (used)
            {
              cell->get_dof_indices(dofs);
              homogeneous.distribute_local_to_global(km, dofs, K_surf);
            }
        }
    K_surf.compress(VectorOperation::add);
    if (membrane_node_weight)
      scale_rows(K_surf, *membrane_node_weight);
  }

  bool
  ViscoelasticSolid::Impl::has_contact() const
  {
    for (const auto &c : contacts)
      if (c->enabled)
        return true;
    return false;
  }

  bool
  ViscoelasticSolid::Impl::face_has_loads(const unsigned int boundary_id) const
  {
    if (tractions.count(boundary_id))
      return true;
    for (const auto &c : contacts)
      if (c->enabled && c->on_boundary(boundary_id))
        return true;
    return false;
  }

  // Contact and surface loads on one boundary face: adds -int phi . t to `local` and, with
  // `matrix`, the penalty stiffness; `tallies` (one per contact) collect the contact forces.
  void
  ViscoelasticSolid::Impl::face_loads(const FEFaceValues<dim>           &ffv,
                                      const std::vector<Tensor<1, dim>> &u_face,
                                      const unsigned int                 boundary_id,
                                      const double                       t,
                                      Vector<double>                    *local,
                                      FullMatrix<double>                *matrix,
                                      std::vector<ContactTally>         *tallies) const
  {
    const unsigned int                   n        = fe.n_dofs_per_cell();
    const auto                           traction = tractions.find(boundary_id);
    std::vector<const ContactBoundary *> acting;
    for (const auto &c : contacts)
      acting.push_back(c->enabled && c->on_boundary(boundary_id) ? c.get() : nullptr);
    std::vector<ContactPoint> gaps(contacts.size());
    for (unsigned int q = 0; q < face_quadrature.size(); ++q)
      {
        Tensor<1, dim> load;
        if (traction != tractions.end())
          load += to_tensor(
              traction->second(to_vec(ffv.quadrature_point(q)), to_vec(ffv.normal_vector(q)), t));
        const Point<dim> &X = ffv.quadrature_point(q);
        for (std::size_t k = 0; k < contacts.size(); ++k)
          {
            gaps[k] = ContactPoint();
            if (!acting[k] || !acting[k]->active_at(X))
              continue;
            acting[k]->add_surface_traction(X, ffv.normal_vector(q), t, load);
            gaps[k] = acting[k]->gap(X, u_face[q], t);
            if (tallies && gaps[k].depth > 0)
              (*tallies)[k].add(gaps[k], acting[k]->penalty(), ffv.JxW(q));
          }
        for (std::size_t k = 0; k < contacts.size(); ++k)
          if (gaps[k].depth > 0)
            load += acting[k]->penalty() * gaps[k].depth * gaps[k].normal;
        if (local)
          for (unsigned int i = 0; i < n; ++i)
            (*local)(i) -= ffv[disp].value(i, q) * load * ffv.JxW(q);
        if (matrix)
          for (std::size_t k = 0; k < contacts.size(); ++k)
            if (gaps[k].depth > 0)
              {
                const double          eps  = acting[k]->penalty();
                const Tensor<2, dim> &dn   = gaps[k].normal_derivative;
                const double          turn = eps * gaps[k].depth;
                for (unsigned int i = 0; i < n; ++i)
                  {
                    const Tensor<1, dim> phi_i = ffv[disp].value(i, q);
                    const double         ni    = phi_i * gaps[k].normal;
                    const Tensor<1, dim> dn_i  = turn * (phi_i * dn);
                    for (unsigned int j = 0; j < n; ++j)
                      {
                        const Tensor<1, dim> phi_j = ffv[disp].value(j, q);
                        (*matrix)(i, j) +=
                            (eps * ni * (phi_j * gaps[k].normal) - dn_i * phi_j) * ffv.JxW(q);
                      }
                  }
              }
      }
  }

  // F(t, y, y'): condensed equilibrium rows, constraint rows u_i - (sum c_ij u_j + g_i(t)), and
  // the viscous-strain rates. With `internal_only` the raw int B^T sigma without loads and
  // without constraints goes to `res.block(0)` (reactions).
  void
  ViscoelasticSolid::Impl::residual(const double               t,
                                    const BlockVector         &yy,
                                    const BlockVector         &yp,
                                    BlockVector               &res,
                                    const bool                 internal_only,
                                    std::vector<ContactTally> *tallies)
  {
    ++stats.residuals;
    res                         = 0;
    ghost_a                     = yy.block(0);
    const bool          finite  = prm.discretization.finite_strain;
    const bool          reduced = prm.discretization.reduced_volumetric;
    FEValues<dim>       fv(mapping,
                     fe,
                     quadrature,
                     update_values | update_gradients | update_quadrature_points |
                         update_JxW_values);
    FEValues<dim>       fvv(mapping, fe, vol_quadrature, update_gradients | update_JxW_values);
    FEFaceValues<dim>   ffv(mapping,
                          fe,
                          face_quadrature,
                          update_values | update_quadrature_points | update_normal_vectors |
                              update_JxW_values);
    FEFaceValues<dim>   fsv(mapping,
                          fe,
                          face_quadrature,
                          update_gradients | update_quadrature_points | update_normal_vectors |
                              update_JxW_values);
    const unsigned int  n = fe.n_dofs_per_cell();
    Vector<double>      local(n);
    NodallyWeightedPart bulk_part(node_weight.get(), local, owned, comm);
    NodallyWeightedPart membrane_part(membrane_node_weight.get(), local, owned, comm);
    Vector<double>     &bulk = bulk_part.local();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<Tensor<2, dim>>          grad(quadrature.size());
    std::vector<double>                  div(vol_quadrature.size());
    std::vector<Tensor<1, dim>>          u_face(face_quadrature.size());
    std::vector<Tensor<2, dim>>          grad_face(face_quadrature.size());
    std::vector<SymTensor>               qk(n_branches);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          local = 0;
          bulk_part.start_cell();
          membrane_part.start_cell();
          fv.reinit(cell);
          fv[disp].get_function_gradients(ghost_a, grad);
          const auto   hist = history.get_data(cell);
          const double w    = assembly_weight(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              for (unsigned int k = 0; k < n_branches; ++k)
                for (unsigned int c = 0; c < 6; ++c)
                  qk[k].access_raw_entry(c) = yy.block(1)[hist[q]->first + 6 * k + c];
              ConstitutiveLaw::FiniteKinematics kin;
              SymTensor s = law.residual_stress(grad[q], qk, !reduced, &kin);
              if (w != 1.0)
                s *= w;
              if (!internal_only && n_branches > 0)
                {
                  const SymTensor dev = deviator(law.strain(grad[q]));
                  for (unsigned int k = 0; k < n_branches; ++k)
                    {
                      SymTensor qk_dot;
                      for (unsigned int c = 0; c < 6; ++c)
                        qk_dot.access_raw_entry(c) = yp.block(1)[hist[q]->first + 6 * k + c];
                      const SymTensor f = qk_dot - law.branch_rate(k, dev, qk[k]);
                      for (unsigned int c = 0; c < 6; ++c)
                        res.block(1)[hist[q]->first + 6 * k + c] = f.access_raw_entry(c);
                    }
                }
              if (finite)
                {
                  // Total Lagrangian: int grad N : P, P = F S.
                  const Tensor<2, dim> P = kin.F * Tensor<2, dim>(s);
                  for (unsigned int i = 0; i < n; ++i)
                    bulk(i) += scalar_product(fv[disp].gradient(i, q), P) * fv.JxW(q);
                }
              else
                for (unsigned int i = 0; i < n; ++i)
                  bulk(i) += (fv[disp].symmetric_gradient(i, q) * s) * fv.JxW(q);
              if (body_force && !internal_only)
                {
                  const Tensor<1, dim> b = to_tensor(body_force(to_vec(fv.quadrature_point(q)), t));
                  for (unsigned int i = 0; i < n; ++i)
                    local(i) -= (fv[disp].value(i, q) * b) * fv.JxW(q);
                }
            }
          if (reduced)
            {
              const double kw = w * kappa;
              fvv.reinit(cell);
              fvv[disp].get_function_divergences(ghost_a, div);
              for (unsigned int q = 0; q < vol_quadrature.size(); ++q)
                for (unsigned int i = 0; i < n; ++i)
                  bulk(i) += fvv[disp].divergence(i, q) * kw * div[q] * fvv.JxW(q);
            }
          // The membrane is part of the body: its force counts in internal_only (reactions)
          // too. It stays geometrically linear under finite strain.
          for (const unsigned int f : cell->face_indices())
            if (membrane_face(cell, f))
              {
                fsv.reinit(cell, f);
                fsv[disp].get_function_gradients(ghost_a, grad_face);
                membrane_forces(fsv, grad_face, 1.0, membrane_part.local());
              }
          if (!internal_only)
            for (const unsigned int f : cell->face_indices())
              if (cell->face(f)->at_boundary() && face_has_loads(cell->face(f)->boundary_id()))
                {
                  ffv.reinit(cell, f);
                  ffv[disp].get_function_values(ghost_a, u_face);
                  face_loads(
                      ffv, u_face, cell->face(f)->boundary_id(), t, &local, nullptr, tallies);
                }
          cell->get_dof_indices(dofs);
          if (internal_only)
            res.block(0).add(dofs, local);
          else
            homogeneous.distribute_local_to_global(local, dofs, res.block(0));
          const AffineConstraints<double> *condense = internal_only ? nullptr : &homogeneous;
          bulk_part.finish_cell(condense, dofs);
          membrane_part.finish_cell(condense, dofs);
        }
    res.block(0).compress(VectorOperation::add);
    res.block(1).compress(VectorOperation::insert);
    bulk_part.add_weighted_to(res.block(0));
    membrane_part.add_weighted_to(res.block(0));
    if (internal_only)
      return;
    res.block(0) -= point_load;
    if (!spring_points.empty())
      add_spring_residual(res.block(0));
    add_shared_constraint_loads(res.block(0), yy.block(0), -1); // the residual holds -loads
    update_constraints(t);
    MPIVector target(yy.block(0));
    constraints_t.distribute(target);
    for (const auto i : owned_constrained)
      res.block(0)[i] = yy.block(0)[i] - target[i];
    res.block(0).compress(VectorOperation::insert);
  }

  void
  ViscoelasticSolid::Impl::assemble_contact_matrix(const double t, const MPIVector &u)
  {
    ghost_a = u;
    FEFaceValues<dim>                    ffv(mapping,
                          fe,
                          face_quadrature,
                          update_values | update_quadrature_points | update_normal_vectors |
                              update_JxW_values);
    const unsigned int                   n = fe.n_dofs_per_cell();
    FullMatrix<double>                   km(n, n);
    std::vector<types::global_dof_index> dofs(n);
    std::vector<Tensor<1, dim>>          u_face(face_quadrature.size());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          km        = 0;
          bool used = false;
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary() && face_has_loads(cell->face(f)->boundary_id()))
              {
                ffv.reinit(cell, f);
                ffv[disp].get_function_values(ghost_a, u_face);
                face_loads(ffv, u_face, cell->face(f)->boundary_id(), t, nullptr, &km, nullptr);
                used = true;
              }
          if (used)
            {
              cell->get_dof_indices(dofs);
              homogeneous.distribute_local_to_global(km, dofs, system_matrix);
            }
        }
  }

  // Finite strain: K_ij = int grad N_i : (grad N_j S + F dS(sym(F^T grad N_j))) at u, with the
  // branch strains eliminated (algorithmic shear modulus g_alg).
  void
  ViscoelasticSolid::Impl::assemble_finite_tangent(const BlockVector &yy, const double g_alg)
  {
    u_lin         = yy.block(0);
    y_lin         = yy;
    system_matrix = 0;
    FEValues<dim>      fv(mapping, fe, quadrature, update_gradients | update_JxW_values);
    const unsigned int n = fe.n_dofs_per_cell();
    FullMatrix<double> km(n, n);
    std::vector<types::global_dof_index> dofs(n);
    std::vector<Tensor<2, dim>>          grad(quadrature.size()), dP(n);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          km = 0;
          fv.reinit(cell);
          fv[disp].get_function_gradients(u_lin, grad);
          const auto hist =
              n_branches ? history.get_data(cell) : std::vector<std::shared_ptr<QPointHistory>>();
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const auto           k = law.kinematics(grad[q]);
              const Tensor<2, dim> St(
                  law.piola_kirchhoff_2(k, grad[q], branch_strains(yy, hist, q)));
              for (unsigned int j = 0; j < n; ++j)
                {
                  const Tensor<2, dim> gj = fv[disp].gradient(j, q);
                  dP[j]                   = gj * St + k.F * Tensor<2, dim>(law.stress_increment(
                                              k, symmetrize(transpose(k.F) * gj), g_alg));
                }
              for (unsigned int i = 0; i < n; ++i)
                {
                  const Tensor<2, dim> gi = fv[disp].gradient(i, q);
                  for (unsigned int j = 0; j < n; ++j)
                    km(i, j) += scalar_product(gi, dP[j]) * fv.JxW(q);
                }
            }
          const double w = assembly_weight(cell);
          if (w != 1.0)
            km *= w;
          cell->get_dof_indices(dofs);
          homogeneous.distribute_local_to_global(km, dofs, system_matrix);
        }
  }

  void
  ViscoelasticSolid::Impl::build_newton_matrix(const double       t,
                                               const BlockVector &yy,
                                               const double       g_alg)
  {
    ++matrix_builds;
    if (prm.discretization.finite_strain)
      assemble_finite_tangent(yy, g_alg);
    else
      {
        system_matrix.copy_from(K_vol);
        system_matrix.add(g_alg, K_dev);
      }
    if (has_contact())
      assemble_contact_matrix(t, yy.block(0));
    if (!spring_points.empty())
      add_spring_matrix();
    system_matrix.compress(VectorOperation::add);
    if (membrane.enabled)
      system_matrix.add(1.0, K_surf);
  }

  void
  ViscoelasticSolid::Impl::setup_jacobian(const double t, const BlockVector &yy, const double a)
  {
    ++stats.jacobian_setups;
    alpha = a;
    // K_vol + G_alg(alpha) K_dev depends on alpha and the stiffness only: the same alpha (the
    // instantaneous one of every equilibration, or a step size IDA keeps) reuses the matrix and
    // its AMG hierarchy.
    const bool constant =
        !prm.discretization.finite_strain && !has_contact() && reuse_preconditioner;
    const double g_alg = law.algorithmic_shear_modulus(a);
    if (constant && a == matrix_alpha && matrix_version == stiffness_version &&
        (lag_preconditioner || preconditioner_g == g_alg))
      return;
    build_newton_matrix(t, yy, g_alg);
    matrix_alpha   = constant ? a : std::numeric_limits<double>::quiet_NaN();
    matrix_version = stiffness_version;
    // In windows the step size, hence G_alg, changes at every window end. The hierarchy of a
    // shear modulus within a factor of two still preconditions CG well (the matrix itself is
    // updated in place, so the result meets the same tolerance): it is kept. Not in advance_to,
    // whose results stay those of a preconditioner built for each matrix.
    // A penalty contact in windows (the coupled microinjection's holding pipette) changes the
    // matrix with its active set at every Newton iterate; the hierarchy of the last one built
    // still preconditions CG (the contact stiffness is local), where a new one at every iterate
    // halved the step rate of the coupled microinjection's injection. Rebuilt by the same rule
    // on G_alg as without contact.
    const bool lagged_contact = !prm.discretization.finite_strain && has_contact() &&
                                reuse_preconditioner && lag_preconditioner;
    if ((constant || lagged_contact) && lag_preconditioner &&
        prm.linear_solver.solver != "direct" && preconditioner_version == stiffness_version &&
        g_alg < 2.0 * preconditioner_g && preconditioner_g < 2.0 * g_alg)
      return;
    linear_solver.initialize(system_matrix, *null_space);
    ++stats.preconditioner_setups;
    const bool reusable    = constant || lagged_contact;
    preconditioner_g       = reusable ? g_alg : std::numeric_limits<double>::quiet_NaN();
    preconditioner_version = stiffness_version;
    // A later window may keep this hierarchy, so a checkpoint must be able to rebuild it (a copy
    // of the entries costs little against the hierarchy's set-up).
    if (reusable)
      preconditioner_matrix_entries = system_matrix_entries();
    else
      preconditioner_matrix_entries.clear();
  }

  // J x = b with J = [[K_inst, -C], [-P/tau, (alpha + 1/tau) I]] (+ contact, + constraint
  // rows); q is eliminated point by point (see the header).
  void
  ViscoelasticSolid::Impl::solve_jacobian(const BlockVector &b, BlockVector &x)
  {
    const auto  &mat     = prm.material;
    const double g_alg   = law.algorithmic_shear_modulus(alpha);
    const bool   reduced = prm.discretization.reduced_volumetric;
    // d: the constraint-row part of x, known directly from b.
    MPIVector d(owned, comm);
    for (const auto i : owned_constrained)
      d[i] = b.block(0)[i];
    d.compress(VectorOperation::insert);
    const bool has_d = d.linfty_norm() > 0;
    ghost_b          = d;

    MPIVector          rhs(owned, comm);
    FEValues<dim>      fv(mapping, fe, quadrature, update_gradients | update_JxW_values);
    FEValues<dim>      fvv(mapping, fe, vol_quadrature, update_gradients | update_JxW_values);
    const unsigned int n = fe.n_dofs_per_cell();
    // As in residual(): the bulk's and the membrane's parts apart when weighted node by node.
    Vector<double>      local(n);
    NodallyWeightedPart bulk_part(node_weight.get(), local, owned, comm);
    NodallyWeightedPart membrane_part(membrane_node_weight.get(), local, owned, comm);
    Vector<double>     &bulk = bulk_part.local();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<SymTensor>               eps_d(quadrature.size());
    std::vector<Tensor<2, dim>>          grad_d(quadrature.size()), grad_lin(quadrature.size());
    std::vector<double>                  div_d(vol_quadrature.size());
    std::vector<Tensor<2, dim>>          grad_face(face_quadrature.size());
    FEFaceValues<dim>                    fsv(mapping,
                          fe,
                          face_quadrature,
                          update_gradients | update_quadrature_points | update_normal_vectors |
                              update_JxW_values);
    const bool                           finite    = prm.discretization.finite_strain;
    const bool                           need_loop = n_branches > 0 || has_d;
    if (need_loop)
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            local = 0;
            bulk_part.start_cell();
            membrane_part.start_cell();
            fv.reinit(cell);
            if (has_d)
              {
                fv[disp].get_function_symmetric_gradients(ghost_b, eps_d);
                fv[disp].get_function_gradients(ghost_b, grad_d);
              }
            if (finite)
              fv[disp].get_function_gradients(u_lin, grad_lin);
            const auto   hist = n_branches > 0 ? history.get_data(cell)
                                               : std::vector<std::shared_ptr<QPointHistory>>();
            const double w    = assembly_weight(cell);
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                SymTensor                         s;
                ConstitutiveLaw::FiniteKinematics kin;
                if (finite)
                  kin = law.kinematics(grad_lin[q]);
                for (unsigned int k = 0; k < n_branches; ++k)
                  {
                    SymTensor bq;
                    for (unsigned int c = 0; c < 6; ++c)
                      bq.access_raw_entry(c) = b.block(1)[hist[q]->first + 6 * k + c];
                    const double tau = mat.branches[k].relaxation_time;
                    s += 2.0 * mat.branches[k].shear_modulus * bq /
                         (std::isinf(alpha) ? 1e300 : alpha + 1.0 / tau);
                  }
                if (finite)
                  {
                    // -K d with the finite-strain tangent, + the branch part of b_q.
                    Tensor<2, dim> P = kin.F * Tensor<2, dim>(s);
                    if (has_d)
                      P -= grad_d[q] * Tensor<2, dim>(law.piola_kirchhoff_2(
                                           kin, grad_lin[q], branch_strains(y_lin, hist, q))) +
                           kin.F * Tensor<2, dim>(law.stress_increment(
                                       kin, symmetrize(transpose(kin.F) * grad_d[q]), g_alg));
                    if (w != 1.0)
                      P *= w;
                    for (unsigned int i = 0; i < n; ++i)
                      bulk(i) += scalar_product(fv[disp].gradient(i, q), P) * fv.JxW(q);
                    continue;
                  }
                if (has_d)
                  {
                    s -= 2.0 * g_alg * deviator(eps_d[q]);
                    if (!reduced)
                      s -= kappa * trace(eps_d[q]) * unit_symmetric_tensor<dim>();
                  }
                if (w != 1.0)
                  s *= w;
                for (unsigned int i = 0; i < n; ++i)
                  bulk(i) += (fv[disp].symmetric_gradient(i, q) * s) * fv.JxW(q);
              }
            if (has_d && reduced)
              {
                const double kw = w * kappa;
                fvv.reinit(cell);
                fvv[disp].get_function_divergences(ghost_b, div_d);
                for (unsigned int q = 0; q < vol_quadrature.size(); ++q)
                  for (unsigned int i = 0; i < n; ++i)
                    bulk(i) -= fvv[disp].divergence(i, q) * kw * div_d[q] * fvv.JxW(q);
              }
            // -K_surf d: K_surf itself has the constrained columns condensed away.
            if (has_d)
              for (const unsigned int f : cell->face_indices())
                if (membrane_face(cell, f))
                  {
                    fsv.reinit(cell, f);
                    fsv[disp].get_function_gradients(ghost_b, grad_face);
                    membrane_forces(fsv, grad_face, -1.0, membrane_part.local());
                  }
            cell->get_dof_indices(dofs);
            homogeneous.distribute_local_to_global(local, dofs, rhs);
            bulk_part.finish_cell(&homogeneous, dofs);
            membrane_part.finish_cell(&homogeneous, dofs);
          }
    rhs.compress(VectorOperation::add);
    bulk_part.add_weighted_to(rhs);
    membrane_part.add_weighted_to(rhs);
    rhs += b.block(0);
    for (const auto i : owned_constrained)
      rhs[i] = 0;
    rhs.compress(VectorOperation::insert);

    MPIVector xu(owned, comm);
    stats.linear_iterations.push_back(solve_displacement(xu, rhs));
    homogeneous.distribute(xu);
    for (const auto i : owned_constrained)
      xu[i] += b.block(0)[i];
    xu.compress(VectorOperation::add);
    x.block(0) = xu;

    if (n_branches == 0)
      return;
    ghost_b = xu;
    std::vector<Tensor<2, dim>> gx(quadrature.size());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[disp].get_function_gradients(ghost_b, gx);
          if (finite)
            fv[disp].get_function_gradients(u_lin, grad_lin);
          const auto hist = history.get_data(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              // the strain increment of x_u: sym(grad x) or sym(F^T grad x)
              const SymTensor dev =
                  deviator(finite ? symmetrize(transpose(law.kinematics(grad_lin[q]).F) * gx[q])
                                  : symmetrize(gx[q]));
              for (unsigned int k = 0; k < n_branches; ++k)
                {
                  const double tau = mat.branches[k].relaxation_time;
                  for (unsigned int c = 0; c < 6; ++c)
                    {
                      const auto i  = hist[q]->first + 6 * k + c;
                      x.block(1)[i] = std::isinf(alpha)
                                          ? 0.0
                                          : (b.block(1)[i] + dev.access_raw_entry(c) / tau) /
                                                (alpha + 1.0 / tau);
                    }
                }
            }
        }
    x.compress(VectorOperation::insert);
  }

  double
  ViscoelasticSolid::Impl::jacobian_consistency_error(const double       a,
                                                      const double       h,
                                                      const unsigned int seed)
  {
    std::mt19937 gen(seed + 7919 * Utilities::MPI::this_mpi_process(comm));
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    BlockVector                            v(partitioning, comm);
    for (const auto i : owned)
      v.block(0)[i] = homogeneous.is_constrained(i) ? 0.0 : d(gen);
    if (!std::isinf(a))
      for (const auto i : q_owned)
        v.block(1)[i] = d(gen);
    v.compress(VectorOperation::insert);
    const double yp_factor = std::isinf(a) ? 0.0 : a;
    BlockVector  yy(y), yp(ydot), rp(partitioning, comm), rm(partitioning, comm),
        x(partitioning, comm);
    yy.add(h, v);
    yp.add(yp_factor * h, v);
    residual(t_now, yy, yp, rp, false);
    yy.add(-2 * h, v);
    yp.add(-2 * yp_factor * h, v);
    residual(t_now, yy, yp, rm, false);
    rp -= rm;
    rp /= 2 * h;
    setup_jacobian(t_now, y, a);
    solve_jacobian(rp, x);
    x -= v;
    return x.l2_norm() / v.l2_norm();
  }
} // namespace cellmech::continuum
