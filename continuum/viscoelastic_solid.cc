#include "continuum/viscoelastic_solid.h"

#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_parallel_block_vector.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>
#include <deal.II/sundials/ida.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <random>

namespace cellmech::continuum
{
  using namespace dealii;
  constexpr int dim = 3;

  namespace
  {
    Point<dim>
    to_point(const Vec3 &v)
    {
      return Point<dim>(v[0], v[1], v[2]);
    }
    Vec3
    to_vec(const Tensor<1, dim> &t)
    {
      return {t[0], t[1], t[2]};
    }
    Tensor<1, dim>
    to_tensor(const Vec3 &v)
    {
      Tensor<1, dim> t;
      for (unsigned int d = 0; d < dim; ++d)
        t[d] = v[d];
      return t;
    }

    class FieldFunction : public Function<dim>
    {
    public:
      explicit FieldFunction(VectorField f)
          : Function<dim>(dim)
          , field(std::move(f))
      {
      }
      double
      value(const Point<dim> &p, const unsigned int component) const override
      {
        return field({p[0], p[1], p[2]}, this->get_time())[component];
      }
      void
      vector_value(const Point<dim> &p, Vector<double> &values) const override
      {
        const Vec3 v = field({p[0], p[1], p[2]}, this->get_time());
        for (unsigned int d = 0; d < dim; ++d)
          values[d] = v[d];
      }

    private:
      VectorField field;
    };

    // Internal variables of one quadrature point live in the IDA state vector (block 1); the
    // history only records where.
    struct QPointHistory
    {
      types::global_dof_index first = 0;
    };

    struct Dirichlet
    {
      unsigned int        boundary_id;
      std::array<bool, 3> components;
      VectorField         value;
    };

    struct LocatedPoint
    {
      Triangulation<dim>::active_cell_iterator cell;
      Point<dim>                               reference;
      bool                                     owned = false;
    };

    // Penalty contact at one surface point: penetration depth and the unit normal pushing the
    // body out of the obstacle.
    struct Contact
    {
      double         depth = 0;
      Tensor<1, dim> normal;
      bool           on_wall = false;
    };
  } // namespace

  LipGap
  rounded_lip_gap(const Pipette &pipette, const double r, const double z)
  {
    const double a  = 0.5 * pipette.wall_thickness;
    const double qr = pipette.inner_radius + a;
    const double z0 = pipette.mouth_z + a;
    const double z1 = pipette.mouth_z + std::max(a, pipette.wall_length);
    const double qz = std::clamp(z, z0, z1);
    const double dr = r - qr, dz = z - qz;
    const double d = std::hypot(dr, dz);
    LipGap       g;
    g.gap     = d - a;
    g.on_wall = qz > z0;
    if (d > 1e-14 * a)
      {
        g.normal_r = dr / d;
        g.normal_z = dz / d;
      }
    else
      g.normal_r = -1.0; // on the segment itself, a full half-wall deep: push towards the axis
    return g;
  }

  struct ViscoelasticSolid::Impl
  {
    Impl(const Parameters &p, MPI_Comm c)
        : prm(p)
        , comm(c)
        , tria(c)
        , fe(FE_Q<dim>(p.degree), dim)
        , dof_handler(tria)
        , mapping(1)
        , quadrature(p.degree + 1)
        , vol_quadrature(p.reduced_volumetric ? p.degree : p.degree + 1)
        , face_quadrature(p.face_quadrature > 0 ? p.face_quadrature : p.degree + 1)
        , n_branches(static_cast<unsigned int>(p.material.branches.size()))
        , kappa(p.material.bulk())
    {
    }

    Parameters                                prm;
    MPI_Comm                                  comm;
    parallel::distributed::Triangulation<dim> tria;
    FESystem<dim>                             fe;
    DoFHandler<dim>                           dof_handler;
    MappingQ<dim>                             mapping;
    QGauss<dim>                               quadrature, vol_quadrature;
    QGauss<dim - 1>                           face_quadrature;
    const FEValuesExtractors::Vector          disp{0};
    unsigned int                              n_branches;
    double                                    kappa;
    IndexSet                                  owned, relevant, q_owned;
    std::vector<IndexSet>                     partitioning;
    AffineConstraints<double>                 hanging, homogeneous, constraints_t;
    double constraints_time = std::numeric_limits<double>::quiet_NaN();
    std::vector<types::global_dof_index>               owned_constrained;
    std::vector<unsigned char>                         owned_component;
    TrilinosWrappers::SparseMatrix                     K_vol, K_dev, system_matrix;
    std::unique_ptr<TrilinosWrappers::PreconditionAMG> amg;
    std::unique_ptr<Epetra_MultiVector>                null_space;
    SolverControl                                      direct_control;
    std::unique_ptr<TrilinosWrappers::SolverDirect>    direct;
    double                                             alpha = 0;
    TrilinosWrappers::MPI::BlockVector                 y, ydot;
    TrilinosWrappers::MPI::Vector                      point_load;
    mutable TrilinosWrappers::MPI::Vector              ghost_a, ghost_b;
    TrilinosWrappers::MPI::Vector u_lin; ///< ghosted: where the finite-strain tangent was taken
    TrilinosWrappers::MPI::BlockVector y_lin; ///< the same state with its branch strains
    CellDataStorage<Triangulation<dim>::cell_iterator, QPointHistory> history;
    types::global_dof_index                                           n_q_total = 0;
    double                                                            t_now     = 0;
    std::vector<Dirichlet>                                            dirichlet;
    std::map<unsigned int, TractionField>                             tractions;
    VectorField                                                       body_force;
    std::unique_ptr<ConeIndenter>                                     indenter;
    std::unique_ptr<Pipette>                                          pipette;
    SolverStatistics                                                  stats;
    mutable std::vector<XDMFEntry>                                    xdmf_entries;
    mutable unsigned int                                              output_counter = 0;
    std::exception_ptr                                                callback_error;

    // ---------------------------------------------------------------- make_grid
    void
    make_grid()
    {
      if (prm.geometry == "block")
        {
          GridGenerator::subdivided_hyper_rectangle(
              tria,
              std::vector<unsigned int>(prm.subdivisions.begin(), prm.subdivisions.end()),
              to_point(prm.block_min),
              to_point(prm.block_max),
              true);
          tria.refine_global(prm.global_refinements);
        }
      else
        {
          GridGenerator::hyper_ball(tria, to_point(prm.ball_center), prm.ball_radius);
          tria.refine_global(prm.global_refinements);
        }
      for (unsigned int r = 0; r < prm.local_refinements; ++r)
        {
          for (const auto &cell : tria.active_cell_iterators())
            if (cell->is_locally_owned() &&
                cell->center().distance(to_point(prm.refinement_center)) <
                    prm.refinement_radius + 0.5 * cell->diameter())
              cell->set_refine_flag();
          tria.execute_coarsening_and_refinement();
        }
      if (prm.geometry == "ball" && prm.flattening_fraction > 0)
        flatten_bottom();
    }

    // A cell resting on a dish: vertices below the contact plane are moved onto it. Done after
    // all refinement so that the spherical manifold cannot pull them back; the geometry is then
    // described by the vertices alone (MappingQ1 everywhere).
    void
    flatten_bottom()
    {
      const double a = prm.flattening_fraction * prm.ball_radius;
      const double plane_z =
          prm.ball_center[2] - std::sqrt(prm.ball_radius * prm.ball_radius - a * a);
      std::vector<bool> moved(tria.n_vertices(), false);
      for (const auto &cell : tria.active_cell_iterators())
        for (const unsigned int v : cell->vertex_indices())
          if (!moved[cell->vertex_index(v)])
            {
              moved[cell->vertex_index(v)] = true;
              Point<dim> &x                = cell->vertex(v);
              if (x[2] < plane_z)
                x[2] = plane_z;
            }
      for (const auto &cell : tria.active_cell_iterators())
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary() &&
              std::abs(face->center()[2] - plane_z) < 1e-10 * prm.ball_radius)
            {
              bool flat = true;
              for (const unsigned int v : face->vertex_indices())
                flat = flat && std::abs(face->vertex(v)[2] - plane_z) < 1e-10 * prm.ball_radius;
              if (flat)
                face->set_boundary_id(1);
            }
      tria.reset_all_manifolds();
    }

    // ---------------------------------------------------------------- setup_system
    void
    build_constraints(AffineConstraints<double> &c,
                      const bool                 homogeneous_values,
                      const double               t) const
    {
      c.clear();
      c.reinit(relevant);
      DoFTools::make_hanging_node_constraints(dof_handler, c);
      for (const auto &bc : dirichlet)
        {
          const ComponentMask mask(std::vector<bool>(bc.components.begin(), bc.components.end()));
          if (homogeneous_values)
            VectorTools::interpolate_boundary_values(
                mapping, dof_handler, bc.boundary_id, Functions::ZeroFunction<dim>(dim), c, mask);
          else
            {
              FieldFunction f(bc.value);
              f.set_time(t);
              VectorTools::interpolate_boundary_values(
                  mapping, dof_handler, bc.boundary_id, f, c, mask);
            }
        }
      c.close();
    }

    void
    update_constraints(const double t)
    {
      if (t == constraints_time)
        return;
      build_constraints(constraints_t, false, t);
      constraints_time = t;
    }

    void
    setup_system()
    {
      dof_handler.distribute_dofs(fe);
      owned    = dof_handler.locally_owned_dofs();
      relevant = DoFTools::extract_locally_relevant_dofs(dof_handler);

      hanging.clear();
      hanging.reinit(relevant);
      DoFTools::make_hanging_node_constraints(dof_handler, hanging);
      hanging.close();
      build_constraints(homogeneous, true, 0.0);
      constraints_time = std::numeric_limits<double>::quiet_NaN();
      owned_constrained.clear();
      for (const auto i : owned)
        if (homogeneous.is_constrained(i))
          owned_constrained.push_back(i);

      DynamicSparsityPattern dsp(relevant);
      DoFTools::make_sparsity_pattern(dof_handler, dsp, homogeneous, false);
      SparsityTools::distribute_sparsity_pattern(dsp, owned, comm, relevant);
      K_vol.reinit(owned, owned, dsp, comm);
      K_dev.reinit(owned, owned, dsp, comm);
      system_matrix.reinit(owned, owned, dsp, comm);

      // Internal variables: 6 components of q_k per branch per quadrature point, numbered
      // contiguously per rank after the ranks before it.
      unsigned long n_owned_cells = 0;
      for (const auto &cell : tria.active_cell_iterators())
        if (cell->is_locally_owned())
          ++n_owned_cells;
      const unsigned long n_per_qp = 6ul * n_branches;
      const unsigned long n_local  = n_owned_cells * quadrature.size() * n_per_qp;
      unsigned long       offset   = 0;
      MPI_Exscan(&n_local, &offset, 1, MPI_UNSIGNED_LONG, MPI_SUM, comm);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        offset = 0;
      n_q_total = Utilities::MPI::sum(n_local, comm);
      q_owned   = IndexSet(n_q_total);
      q_owned.add_range(offset, offset + n_local);
      q_owned.compress();
      partitioning = {owned, q_owned};

      history.clear();
      types::global_dof_index next = offset;
      for (const auto &cell : tria.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            history.initialize(cell, quadrature.size());
            for (auto &h : history.get_data(cell))
              {
                h->first = next;
                next += n_per_qp;
              }
          }

      y.reinit(partitioning, comm);
      y_lin.reinit(partitioning, comm);
      ydot.reinit(partitioning, comm);
      point_load.reinit(owned, comm);
      ghost_a.reinit(owned, relevant, comm);
      ghost_b.reinit(owned, relevant, comm);
      u_lin.reinit(owned, relevant, comm);

      owned_component.assign(owned.n_elements(), 0);
      std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < dofs.size(); ++i)
              if (owned.is_element(dofs[i]))
                owned_component[owned.index_within_set(dofs[i])] =
                    static_cast<unsigned char>(fe.system_to_component_index(i).first);
          }

      assemble_system();
      build_null_space();
    }

    // ---------------------------------------------------------------- assemble_system
    // The two constant parts of the stiffness: volumetric (K) and deviatoric per unit shear
    // modulus. Every Newton matrix is K_vol + G_alg(alpha) K_dev (+ contact), so nothing is
    // reassembled when IDA changes its step.
    void
    assemble_system()
    {
      K_vol = 0;
      K_dev = 0;
      FEValues<dim>      fv(mapping, fe, quadrature, update_gradients | update_JxW_values);
      FEValues<dim>      fvv(mapping, fe, vol_quadrature, update_gradients | update_JxW_values);
      const unsigned int n = fe.n_dofs_per_cell();
      FullMatrix<double> kv(n, n), kd(n, n);
      std::vector<types::global_dof_index> dofs(n);
      std::vector<SymmetricTensor<2, dim>> deps(n);
      std::vector<double>                  div(n);
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            kv = 0;
            kd = 0;
            fv.reinit(cell);
            fvv.reinit(cell);
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                for (unsigned int i = 0; i < n; ++i)
                  deps[i] = deviator(fv[disp].symmetric_gradient(i, q));
                for (unsigned int i = 0; i < n; ++i)
                  for (unsigned int j = 0; j <= i; ++j)
                    kd(i, j) += 2.0 * (deps[i] * deps[j]) * fv.JxW(q);
              }
            for (unsigned int q = 0; q < vol_quadrature.size(); ++q)
              {
                for (unsigned int i = 0; i < n; ++i)
                  div[i] = fvv[disp].divergence(i, q);
                for (unsigned int i = 0; i < n; ++i)
                  for (unsigned int j = 0; j <= i; ++j)
                    kv(i, j) += kappa * div[i] * div[j] * fvv.JxW(q);
              }
            for (unsigned int i = 0; i < n; ++i)
              for (unsigned int j = i + 1; j < n; ++j)
                {
                  kd(i, j) = kd(j, i);
                  kv(i, j) = kv(j, i);
                }
            cell->get_dof_indices(dofs);
            homogeneous.distribute_local_to_global(kv, dofs, K_vol);
            homogeneous.distribute_local_to_global(kd, dofs, K_dev);
          }
      K_vol.compress(VectorOperation::add);
      K_dev.compress(VectorOperation::add);
    }

    // Six rigid-body modes (three translations, three rotations) as the AMG near-null space;
    // with only the translations ML coarsens elasticity poorly and the iteration counts grow.
    void
    build_null_space()
    {
      const Epetra_Map &map = K_vol.trilinos_matrix().DomainMap();
      null_space            = std::make_unique<Epetra_MultiVector>(map, 6, true);
      Quadrature<dim>                      support(fe.get_unit_support_points());
      FEValues<dim>                        fv(mapping, fe, support, update_quadrature_points);
      std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fv.reinit(cell);
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < dofs.size(); ++i)
              {
                const int lid = map.LID(static_cast<int>(dofs[i]));
                if (lid < 0)
                  continue;
                const unsigned int c  = fe.system_to_component_index(i).first;
                const Point<dim>  &x  = fv.quadrature_point(i);
                (*null_space)[c][lid] = 1.0;
                // rotation about z: (-y, x, 0); about x: (0, -z, y); about y: (z, 0, -x)
                (*null_space)[3][lid] = (c == 0) ? -x[1] : (c == 1) ? x[0] : 0.0;
                (*null_space)[4][lid] = (c == 1) ? -x[2] : (c == 2) ? x[1] : 0.0;
                (*null_space)[5][lid] = (c == 2) ? -x[0] : (c == 0) ? x[2] : 0.0;
              }
          }
    }

    // ---------------------------------------------------------------- kinematics and stress
    // The strain that drives the branches: eps = sym(H) (small) or the Green-Lagrange strain
    // E = sym(H) + H^T H / 2 (finite), H = grad u.
    SymmetricTensor<2, dim>
    strain_of(const Tensor<2, dim> &H) const
    {
      if (!prm.finite_strain)
        return symmetrize(H);
      return symmetrize(H) + 0.5 * symmetrize(transpose(H) * H);
    }

    // Finite strain at one point: F, C^-1, ln J.
    struct FiniteKinematics
    {
      Tensor<2, dim>          F;
      SymmetricTensor<2, dim> Ci;
      double                  log_J = 0;
    };

    FiniteKinematics
    kinematics(const Tensor<2, dim> &H) const
    {
      FiniteKinematics k;
      k.F = H;
      for (unsigned int d = 0; d < dim; ++d)
        k.F[d][d] += 1.0;
      const double J = determinant(k.F);
      if (!(J > 0))
        throw std::runtime_error("continuum: inverted element (det F <= 0) in the finite-strain "
                                 "solid; reduce the load step");
      k.Ci    = invert(symmetrize(transpose(k.F) * k.F));
      k.log_J = std::log(J);
      return k;
    }

    double
    lame_lambda() const
    {
      return kappa - 2.0 / 3.0 * prm.material.long_term_shear_modulus;
    }

    // Neo-Hookean S = G_inf (I - C^-1) + lambda ln J C^-1 (small-strain limit: K tr eps I +
    // 2 G_inf dev eps).
    SymmetricTensor<2, dim>
    neo_hooke_stress(const FiniteKinematics &k) const
    {
      const double G = prm.material.long_term_shear_modulus;
      return G * (unit_symmetric_tensor<dim>() - k.Ci) + lame_lambda() * k.log_J * k.Ci;
    }

    // dS for a Green-Lagrange increment dE with the branch strains eliminated (algorithmic shear
    // modulus g_alg): 2 (G - lambda ln J) C^-1 dE C^-1 + lambda (C^-1 : dE) C^-1
    // + 2 (g_alg - G) dev dE.
    SymmetricTensor<2, dim>
    stress_increment(const FiniteKinematics        &k,
                     const SymmetricTensor<2, dim> &dE,
                     const double                   g_alg) const
    {
      const double         G  = prm.material.long_term_shear_modulus;
      const double         la = lame_lambda();
      const Tensor<2, dim> ci(k.Ci);
      return 2.0 * (G - la * k.log_J) * symmetrize(ci * Tensor<2, dim>(dE) * ci) +
             la * (k.Ci * dE) * k.Ci + 2.0 * (g_alg - G) * deviator(dE);
    }

    // Cauchy stress from grad u and the branch strains (small strain: sigma itself).
    SymmetricTensor<2, dim>
    cauchy_stress(const Tensor<2, dim> &H, const std::vector<SymmetricTensor<2, dim>> &q) const
    {
      const auto                   &mat = prm.material;
      const SymmetricTensor<2, dim> dev = deviator(strain_of(H));
      SymmetricTensor<2, dim>       s;
      for (unsigned int k = 0; k < n_branches; ++k)
        s += 2.0 * mat.branches[k].shear_modulus * (dev - q[k]);
      if (!prm.finite_strain)
        return s + 2.0 * mat.long_term_shear_modulus * dev +
               kappa * trace(symmetrize(H)) * unit_symmetric_tensor<dim>();
      const FiniteKinematics k = kinematics(H);
      s += neo_hooke_stress(k);
      return symmetrize(k.F * Tensor<2, dim>(s) * transpose(k.F)) / std::exp(k.log_J);
    }

    std::vector<SymmetricTensor<2, dim>>
    branch_strains(const Triangulation<dim>::cell_iterator &cell, const unsigned int q) const
    {
      std::vector<SymmetricTensor<2, dim>> qs(n_branches);
      if (n_branches == 0)
        return qs;
      const auto hist = history.get_data(cell);
      for (unsigned int k = 0; k < n_branches; ++k)
        for (unsigned int c = 0; c < 6; ++c)
          qs[k].access_raw_entry(c) = y.block(1)[hist[q]->first + 6 * k + c];
      return qs;
    }

    // ---------------------------------------------------------------- contact geometry
    bool
    has_contact() const
    {
      return indenter || pipette;
    }

    // X: reference position of the surface point, u: its displacement.
    Contact
    cone_contact(const Point<dim> &X, const Tensor<1, dim> &u, const double t) const
    {
      Contact          c;
      const Point<dim> a  = to_point(indenter->apex(t));
      const double     th = indenter->half_angle;
      if (indenter->linearized)
        {
          // Small strain (Sneddon): the surface height z + u_z against the flank height at the
          // reference radius, a_z + r cot(alpha); the obstacle pushes along -z.
          const double r = std::hypot(X[0] - a[0], X[1] - a[1]);
          const double d = X[2] + u[2] - a[2] - r / std::tan(th);
          if (d <= 0)
            return c;
          c.depth     = d;
          c.normal[2] = -1.0;
          return c;
        }
      const Point<dim> x  = X + u;
      const double     dx = x[0] - a[0], dy = x[1] - a[1], dz = x[2] - a[2];
      const double     r = std::hypot(dx, dy);
      // Signed distance into the cone (positive inside) for points closer to the flank than to
      // the apex; below the apex nothing touches.
      const double d = dz * std::sin(th) - r * std::cos(th);
      if (d <= 0 || dz < 0)
        return c;
      Tensor<1, dim> er;
      if (r > 1e-14)
        {
          er[0] = dx / r;
          er[1] = dy / r;
        }
      c.depth     = d;
      c.normal    = std::cos(th) * er;
      c.normal[2] = -std::sin(th);
      return c;
    }

    Contact
    rim_contact(const Point<dim> &X, const Tensor<1, dim> &u) const
    {
      Contact          c;
      const Point<dim> x  = pipette->linearized ? X : X + u;
      const double     dx = x[0] - pipette->axis_point[0], dy = x[1] - pipette->axis_point[1];
      double           r = std::hypot(dx, dy);
      const double     z = X[2] + u[2];
      if (pipette->lip == Pipette::Lip::rounded)
        {
          // One capsule (lip and inner wall) with a smooth normal. The radial position: reference
          // radius plus the radial displacement (small strain) or the displaced radius.
          Tensor<1, dim> er;
          if (r > 1e-14)
            {
              er[0] = dx / r;
              er[1] = dy / r;
            }
          if (pipette->linearized)
            r += u * er;
          const LipGap g = rounded_lip_gap(*pipette, r, z);
          if (g.gap >= 0)
            return c;
          c.depth     = -g.gap;
          c.normal    = g.normal_r * er;
          c.normal[2] = g.normal_z;
          c.on_wall   = g.on_wall;
          return c;
        }
      const double dz = z - pipette->mouth_z;
      const double dr = r - pipette->inner_radius;
      // Flat rim: only the rim face (the annulus R_p < r < R_p + wall at the mouth) pushes back,
      // along -z. Choosing between rim and inner wall by the shallower penetration made the normal
      // jump at the inner edge and Newton chatter; the rounded lip replaces that.
      if (dz <= 0 || dr <= 0 || r > pipette->inner_radius + pipette->wall_thickness)
        return c;
      c.depth     = dz;
      c.normal[2] = -1.0;
      return c;
    }

    bool
    inside_mouth(const Point<dim> &x) const
    {
      const double r = std::hypot(x[0] - pipette->axis_point[0], x[1] - pipette->axis_point[1]);
      return r < pipette->inner_radius;
    }

    // Contact and surface loads on one boundary face: adds -int phi . t to `local` and, with
    // `matrix`, the penalty stiffness. Returns the force on the body by obstacle kind.
    void
    face_loads(const FEFaceValues<dim>           &ffv,
               const std::vector<Tensor<1, dim>> &u_face,
               const unsigned int                 boundary_id,
               const double                       t,
               Vector<double>                    *local,
               FullMatrix<double>                *matrix,
               Tensor<1, dim>                    *cone_force,
               PipetteContact                    *rim_force) const
    {
      const unsigned int n  = fe.n_dofs_per_cell();
      auto               in = [&](const std::vector<unsigned int> &ids) {
        return std::find(ids.begin(), ids.end(), boundary_id) != ids.end();
      };
      const auto traction = tractions.find(boundary_id);
      const bool cone     = indenter && in(indenter->boundary_ids);
      const bool pip      = pipette && in(pipette->boundary_ids);
      for (unsigned int q = 0; q < face_quadrature.size(); ++q)
        {
          Tensor<1, dim> load;
          if (traction != tractions.end())
            load += to_tensor(
                traction->second(to_vec(ffv.quadrature_point(q)), to_vec(ffv.normal_vector(q)), t));
          std::array<std::pair<Contact, double>, 2> contacts;
          if (cone)
            {
              contacts[0] = {cone_contact(ffv.quadrature_point(q), u_face[q], t),
                             indenter->penalty};
              if (cone_force)
                *cone_force += indenter->penalty * contacts[0].first.depth *
                               contacts[0].first.normal * ffv.JxW(q);
            }
          if (pip)
            {
              // Suction: the pressure drop acts on the surface inside the mouth, pulling outward
              // along the surface normal (into the pipette).
              // Where the pressure acts is decided in the reference configuration (small strain):
              // a region that moved with the iterate would make Newton chatter.
              if (inside_mouth(ffv.quadrature_point(q)) && ffv.normal_vector(q)[2] > 0)
                load += pipette->suction_pressure(t) * ffv.normal_vector(q);
              contacts[1] = {rim_contact(ffv.quadrature_point(q), u_face[q]), pipette->penalty};
              if (rim_force && contacts[1].first.depth > 0)
                {
                  const Contact &c  = contacts[1].first;
                  const double   tr = pipette->penalty * c.depth;
                  for (unsigned int d = 0; d < dim; ++d)
                    rim_force->force[d] += tr * c.normal[d] * ffv.JxW(q);
                  (c.on_wall ? rim_force->wall_force : rim_force->lip_force) += tr * ffv.JxW(q);
                  rim_force->max_depth    = std::max(rim_force->max_depth, c.depth);
                  rim_force->max_traction = std::max(rim_force->max_traction, tr);
                }
            }
          for (const auto &[c, eps] : contacts)
            if (c.depth > 0)
              load += eps * c.depth * c.normal;
          if (local)
            for (unsigned int i = 0; i < n; ++i)
              (*local)(i) -= ffv[disp].value(i, q) * load * ffv.JxW(q);
          if (matrix)
            for (const auto &[c, eps] : contacts)
              if (c.depth > 0)
                for (unsigned int i = 0; i < n; ++i)
                  {
                    const double ni = ffv[disp].value(i, q) * c.normal;
                    for (unsigned int j = 0; j < n; ++j)
                      (*matrix)(i, j) += eps * ni * (ffv[disp].value(j, q) * c.normal) * ffv.JxW(q);
                  }
        }
    }

    bool
    face_has_loads(const unsigned int boundary_id) const
    {
      auto in = [&](const std::vector<unsigned int> &ids) {
        return std::find(ids.begin(), ids.end(), boundary_id) != ids.end();
      };
      return tractions.count(boundary_id) || (indenter && in(indenter->boundary_ids)) ||
             (pipette && in(pipette->boundary_ids));
    }

    // ---------------------------------------------------------------- residual
    // F(t, y, y'): condensed equilibrium rows, constraint rows u_i - (sum c_ij u_j + g_i(t)), and
    // the viscous-strain rates. With `internal_only` the raw int B^T sigma without loads and
    // without constraints goes to `res.block(0)` (reactions).
    void
    residual(const double                              t,
             const TrilinosWrappers::MPI::BlockVector &yy,
             const TrilinosWrappers::MPI::BlockVector &yp,
             TrilinosWrappers::MPI::BlockVector       &res,
             const bool                                internal_only,
             Tensor<1, dim>                           *cone_force = nullptr,
             PipetteContact                           *rim_force  = nullptr)
    {
      ++stats.residuals;
      res                    = 0;
      ghost_a                = yy.block(0);
      const auto        &mat = prm.material;
      FEValues<dim>      fv(mapping,
                       fe,
                       quadrature,
                       update_values | update_gradients | update_quadrature_points |
                           update_JxW_values);
      FEValues<dim>      fvv(mapping, fe, vol_quadrature, update_gradients | update_JxW_values);
      FEFaceValues<dim>  ffv(mapping,
                            fe,
                            face_quadrature,
                            update_values | update_quadrature_points | update_normal_vectors |
                                update_JxW_values);
      const unsigned int n = fe.n_dofs_per_cell();
      Vector<double>     local(n);
      std::vector<types::global_dof_index> dofs(n);
      std::vector<Tensor<2, dim>>          grad(quadrature.size());
      std::vector<double>                  div(vol_quadrature.size());
      std::vector<Tensor<1, dim>>          u_face(face_quadrature.size());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            local = 0;
            fv.reinit(cell);
            fv[disp].get_function_gradients(ghost_a, grad);
            const auto hist = history.get_data(cell);
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                const SymmetricTensor<2, dim> strain = strain_of(grad[q]);
                const SymmetricTensor<2, dim> dev    = deviator(strain);
                SymmetricTensor<2, dim>       s =
                    prm.finite_strain
                              ? SymmetricTensor<2, dim>()
                              : SymmetricTensor<2, dim>(2.0 * mat.long_term_shear_modulus * dev);
                for (unsigned int k = 0; k < n_branches; ++k)
                  {
                    SymmetricTensor<2, dim> qk, qk_dot;
                    for (unsigned int c = 0; c < 6; ++c)
                      {
                        qk.access_raw_entry(c)     = yy.block(1)[hist[q]->first + 6 * k + c];
                        qk_dot.access_raw_entry(c) = yp.block(1)[hist[q]->first + 6 * k + c];
                      }
                    s += 2.0 * mat.branches[k].shear_modulus * (dev - qk);
                    if (!internal_only)
                      {
                        const SymmetricTensor<2, dim> f =
                            qk_dot - (dev - qk) / mat.branches[k].relaxation_time;
                        for (unsigned int c = 0; c < 6; ++c)
                          res.block(1)[hist[q]->first + 6 * k + c] = f.access_raw_entry(c);
                      }
                  }
                if (prm.finite_strain)
                  {
                    // Total Lagrangian: int grad N : P, P = F S.
                    const FiniteKinematics k = kinematics(grad[q]);
                    s += neo_hooke_stress(k);
                    const Tensor<2, dim> P = k.F * Tensor<2, dim>(s);
                    for (unsigned int i = 0; i < n; ++i)
                      local(i) += scalar_product(fv[disp].gradient(i, q), P) * fv.JxW(q);
                  }
                else
                  {
                    if (!prm.reduced_volumetric)
                      s += kappa * trace(strain) * unit_symmetric_tensor<dim>();
                    for (unsigned int i = 0; i < n; ++i)
                      local(i) += (fv[disp].symmetric_gradient(i, q) * s) * fv.JxW(q);
                  }
                if (body_force && !internal_only)
                  {
                    const Tensor<1, dim> b =
                        to_tensor(body_force(to_vec(fv.quadrature_point(q)), t));
                    for (unsigned int i = 0; i < n; ++i)
                      local(i) -= (fv[disp].value(i, q) * b) * fv.JxW(q);
                  }
              }
            if (prm.reduced_volumetric)
              {
                fvv.reinit(cell);
                fvv[disp].get_function_divergences(ghost_a, div);
                for (unsigned int q = 0; q < vol_quadrature.size(); ++q)
                  for (unsigned int i = 0; i < n; ++i)
                    local(i) += fvv[disp].divergence(i, q) * kappa * div[q] * fvv.JxW(q);
              }
            if (!internal_only)
              for (const unsigned int f : cell->face_indices())
                if (cell->face(f)->at_boundary() && face_has_loads(cell->face(f)->boundary_id()))
                  {
                    ffv.reinit(cell, f);
                    ffv[disp].get_function_values(ghost_a, u_face);
                    face_loads(ffv,
                               u_face,
                               cell->face(f)->boundary_id(),
                               t,
                               &local,
                               nullptr,
                               cone_force,
                               rim_force);
                  }
            cell->get_dof_indices(dofs);
            if (internal_only)
              res.block(0).add(dofs, local);
            else
              homogeneous.distribute_local_to_global(local, dofs, res.block(0));
          }
      res.block(0).compress(VectorOperation::add);
      res.block(1).compress(VectorOperation::insert);
      if (internal_only)
        return;
      res.block(0) -= point_load;
      update_constraints(t);
      TrilinosWrappers::MPI::Vector target(yy.block(0));
      constraints_t.distribute(target);
      for (const auto i : owned_constrained)
        res.block(0)[i] = yy.block(0)[i] - target[i];
      res.block(0).compress(VectorOperation::insert);
    }

    // ---------------------------------------------------------------- Jacobian
    void
    assemble_contact_matrix(const double t, const TrilinosWrappers::MPI::Vector &u)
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
                  face_loads(
                      ffv, u_face, cell->face(f)->boundary_id(), t, nullptr, &km, nullptr, nullptr);
                  used = true;
                }
            if (used)
              {
                cell->get_dof_indices(dofs);
                homogeneous.distribute_local_to_global(km, dofs, system_matrix);
              }
          }
    }

    // Second Piola-Kirchhoff stress at a point of the state yy (finite strain).
    SymmetricTensor<2, dim>
    piola_kirchhoff_2(const FiniteKinematics                            &k,
                      const Tensor<2, dim>                              &H,
                      const TrilinosWrappers::MPI::BlockVector          &yy,
                      const std::vector<std::shared_ptr<QPointHistory>> &hist,
                      const unsigned int                                 q) const
    {
      const SymmetricTensor<2, dim> dev = deviator(strain_of(H));
      SymmetricTensor<2, dim>       S   = neo_hooke_stress(k);
      for (unsigned int b = 0; b < n_branches; ++b)
        {
          SymmetricTensor<2, dim> qb;
          for (unsigned int c = 0; c < 6; ++c)
            qb.access_raw_entry(c) = yy.block(1)[hist[q]->first + 6 * b + c];
          S += 2.0 * prm.material.branches[b].shear_modulus * (dev - qb);
        }
      return S;
    }

    // Finite strain: K_ij = int grad N_i : (grad N_j S + F dS(sym(F^T grad N_j))) at u, with the
    // branch strains eliminated (algorithmic shear modulus g_alg).
    void
    assemble_finite_tangent(const TrilinosWrappers::MPI::BlockVector &yy, const double g_alg)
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
                const FiniteKinematics k = kinematics(grad[q]);
                const Tensor<2, dim>   St(piola_kirchhoff_2(k, grad[q], yy, hist, q));
                for (unsigned int j = 0; j < n; ++j)
                  {
                    const Tensor<2, dim> gj = fv[disp].gradient(j, q);
                    dP[j]                   = gj * St + k.F * Tensor<2, dim>(stress_increment(
                                                k, symmetrize(transpose(k.F) * gj), g_alg));
                  }
                for (unsigned int i = 0; i < n; ++i)
                  {
                    const Tensor<2, dim> gi = fv[disp].gradient(i, q);
                    for (unsigned int j = 0; j < n; ++j)
                      km(i, j) += scalar_product(gi, dP[j]) * fv.JxW(q);
                  }
              }
            cell->get_dof_indices(dofs);
            homogeneous.distribute_local_to_global(km, dofs, system_matrix);
          }
    }

    void
    setup_jacobian(const double t, const TrilinosWrappers::MPI::BlockVector &yy, const double a)
    {
      ++stats.jacobian_setups;
      alpha = a;
      if (prm.finite_strain)
        assemble_finite_tangent(yy, prm.material.algorithmic_shear_modulus(a));
      else
        {
          system_matrix.copy_from(K_vol);
          system_matrix.add(prm.material.algorithmic_shear_modulus(a), K_dev);
        }
      if (has_contact())
        assemble_contact_matrix(t, yy.block(0));
      system_matrix.compress(VectorOperation::add);
      if (prm.linear_solver == "direct")
        {
          direct = std::make_unique<TrilinosWrappers::SolverDirect>(direct_control);
          direct->initialize(system_matrix);
          return;
        }
      TrilinosWrappers::PreconditionAMG::AdditionalData data;
      data.elliptic              = true;
      data.higher_order_elements = prm.degree > 1;
      data.smoother_sweeps       = prm.amg_smoother_sweeps;
      data.w_cycle               = prm.amg_w_cycle;
      data.aggregation_threshold = prm.amg_aggregation_threshold;
      Teuchos::ParameterList              list;
      std::unique_ptr<Epetra_MultiVector> translations;
      data.set_parameters(list, translations, system_matrix);
      list.set("null space: type", "pre-computed");
      list.set("null space: dimension", null_space->NumVectors());
      list.set("null space: vectors", null_space->Values());
      list.set("coarse: max size", static_cast<int>(prm.amg_coarse_size));
      amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
      amg->initialize(system_matrix, list);
    }

    void
    linear_solve(TrilinosWrappers::MPI::Vector &x, const TrilinosWrappers::MPI::Vector &b)
    {
      if (prm.linear_solver == "direct")
        {
          direct->solve(x, b);
          stats.linear_iterations.push_back(1);
          return;
        }
      const double  norm = b.l2_norm();
      SolverControl control(prm.max_linear_iterations,
                            std::max(prm.linear_tolerance * norm, 1e-300));
      x = 0;
      if (norm == 0)
        {
          stats.linear_iterations.push_back(0);
          return;
        }
      if (prm.linear_solver == "gmres-amg")
        {
          SolverGMRES<TrilinosWrappers::MPI::Vector> solver(control);
          solver.solve(system_matrix, x, b, *amg);
        }
      else
        {
          SolverCG<TrilinosWrappers::MPI::Vector> solver(control);
          solver.solve(system_matrix, x, b, *amg);
        }
      stats.linear_iterations.push_back(control.last_step());
    }

    // J x = b with J = [[K_inst, -C], [-P/tau, (alpha + 1/tau) I]] (+ contact, + constraint
    // rows); q is eliminated point by point (see the header).
    void
    solve_jacobian(const TrilinosWrappers::MPI::BlockVector &b,
                   TrilinosWrappers::MPI::BlockVector       &x)
    {
      const auto  &mat   = prm.material;
      const double g_alg = mat.algorithmic_shear_modulus(alpha);
      // d: the constraint-row part of x, known directly from b.
      TrilinosWrappers::MPI::Vector d(owned, comm);
      for (const auto i : owned_constrained)
        d[i] = b.block(0)[i];
      d.compress(VectorOperation::insert);
      const bool has_d = d.linfty_norm() > 0;
      ghost_b          = d;

      TrilinosWrappers::MPI::Vector rhs(owned, comm);
      FEValues<dim>      fv(mapping, fe, quadrature, update_gradients | update_JxW_values);
      FEValues<dim>      fvv(mapping, fe, vol_quadrature, update_gradients | update_JxW_values);
      const unsigned int n = fe.n_dofs_per_cell();
      Vector<double>     local(n);
      std::vector<types::global_dof_index> dofs(n);
      std::vector<SymmetricTensor<2, dim>> eps_d(quadrature.size());
      std::vector<Tensor<2, dim>>          grad_d(quadrature.size()), grad_lin(quadrature.size());
      std::vector<double>                  div_d(vol_quadrature.size());
      const bool                           finite    = prm.finite_strain;
      const bool                           need_loop = n_branches > 0 || has_d;
      if (need_loop)
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              local = 0;
              fv.reinit(cell);
              if (has_d)
                {
                  fv[disp].get_function_symmetric_gradients(ghost_b, eps_d);
                  fv[disp].get_function_gradients(ghost_b, grad_d);
                }
              if (finite)
                fv[disp].get_function_gradients(u_lin, grad_lin);
              const auto hist = n_branches > 0 ? history.get_data(cell)
                                               : std::vector<std::shared_ptr<QPointHistory>>();
              for (unsigned int q = 0; q < quadrature.size(); ++q)
                {
                  SymmetricTensor<2, dim> s;
                  FiniteKinematics        kin;
                  if (finite)
                    kin = kinematics(grad_lin[q]);
                  for (unsigned int k = 0; k < n_branches; ++k)
                    {
                      SymmetricTensor<2, dim> bq;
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
                        P -= grad_d[q] * Tensor<2, dim>(
                                             piola_kirchhoff_2(kin, grad_lin[q], y_lin, hist, q)) +
                             kin.F * Tensor<2, dim>(stress_increment(
                                         kin, symmetrize(transpose(kin.F) * grad_d[q]), g_alg));
                      for (unsigned int i = 0; i < n; ++i)
                        local(i) += scalar_product(fv[disp].gradient(i, q), P) * fv.JxW(q);
                      continue;
                    }
                  if (has_d)
                    {
                      s -= 2.0 * g_alg * deviator(eps_d[q]);
                      if (!prm.reduced_volumetric)
                        s -= kappa * trace(eps_d[q]) * unit_symmetric_tensor<dim>();
                    }
                  for (unsigned int i = 0; i < n; ++i)
                    local(i) += (fv[disp].symmetric_gradient(i, q) * s) * fv.JxW(q);
                }
              if (has_d && prm.reduced_volumetric)
                {
                  fvv.reinit(cell);
                  fvv[disp].get_function_divergences(ghost_b, div_d);
                  for (unsigned int q = 0; q < vol_quadrature.size(); ++q)
                    for (unsigned int i = 0; i < n; ++i)
                      local(i) -= fvv[disp].divergence(i, q) * kappa * div_d[q] * fvv.JxW(q);
                }
              cell->get_dof_indices(dofs);
              homogeneous.distribute_local_to_global(local, dofs, rhs);
            }
      rhs.compress(VectorOperation::add);
      rhs += b.block(0);
      for (const auto i : owned_constrained)
        rhs[i] = 0;
      rhs.compress(VectorOperation::insert);

      TrilinosWrappers::MPI::Vector xu(owned, comm);
      linear_solve(xu, rhs);
      homogeneous.distribute(xu);
      for (const auto i : owned_constrained)
        xu[i] += b.block(0)[i];
      xu.compress(VectorOperation::insert);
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
                const SymmetricTensor<2, dim> dev =
                    deviator(finite ? symmetrize(transpose(kinematics(grad_lin[q]).F) * gx[q])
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

    // ---------------------------------------------------------------- solve
    // Equilibrium for the current viscous strains (elastic response to a load change): Newton
    // with the instantaneous modulus; one step without contact.
    void
    equilibrate(const double t)
    {
      TrilinosWrappers::MPI::BlockVector res(partitioning, comm), dx(partitioning, comm);
      // Reference size of the residual: the larger of the first residual (the out-of-balance
      // load) and the internal force int B^T sigma of the current state (which balances the
      // loads already carried). Relative to the first residual alone, a state that is already in
      // equilibrium (an output time with unchanged loads) would have to reduce its round-off.
      residual(t, y, ydot, res, true);
      double scale = res.block(0).l2_norm();
      for (unsigned int it = 0; it < 50; ++it)
        {
          residual(t, y, ydot, res, false);
          const double norm = res.block(0).l2_norm();
          if (it == 0)
            scale = std::max(scale, norm);
          // The linear solves are inexact (relative tolerance), so the Newton residual cannot
          // drop much below that tolerance times the reference.
          const double tol = std::max(1e-10, 10.0 * prm.linear_tolerance) * scale;
          // Penalty contact is only semi-smooth: a quadrature point at the edge of the contact
          // zone may switch in and out; after 20 iterations a residual reduced by 1e-6 is taken.
          const bool linear = !has_contact() && !prm.finite_strain;
          if (norm == 0 || norm <= tol || (it > 0 && linear) || (it >= 20 && norm <= 1e-6 * scale))
            break;
          setup_jacobian(t, y, std::numeric_limits<double>::infinity());
          res.block(1) = 0;
          solve_jacobian(res, dx);
          y.block(0) -= dx.block(0);
          // With contact the active set may cycle between iterates (piecewise-linear penalty):
          // halve the step while the residual grows.
          if (!linear)
            for (double step = 0.5; step > 1.0 / 64; step *= 0.5)
              {
                residual(t, y, ydot, res, false);
                if (res.block(0).l2_norm() <= norm)
                  break;
                y.block(0).add(step, dx.block(0));
              }
          if (it == 49)
            throw std::runtime_error(
                "continuum: equilibrium Newton did not converge (contact or finite strain)");
        }
      update_rates();
    }

    void
    update_rates()
    {
      if (n_branches == 0)
        return;
      ghost_a = y.block(0);
      FEValues<dim>               fv(mapping, fe, quadrature, update_gradients);
      std::vector<Tensor<2, dim>> grad(quadrature.size());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fv.reinit(cell);
            fv[disp].get_function_gradients(ghost_a, grad);
            const auto hist = history.get_data(cell);
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                const SymmetricTensor<2, dim> dev = deviator(strain_of(grad[q]));
                for (unsigned int k = 0; k < n_branches; ++k)
                  for (unsigned int c = 0; c < 6; ++c)
                    {
                      const auto i     = hist[q]->first + 6 * k + c;
                      ydot.block(1)[i] = (dev.access_raw_entry(c) - y.block(1)[i]) /
                                         prm.material.branches[k].relaxation_time;
                    }
              }
          }
      ydot.compress(VectorOperation::insert);
    }

    void
    advance_to(const double                       t_end,
               const double                       interval,
               const std::function<void(double)> &observer)
    {
      if (!(t_end > t_now))
        throw std::invalid_argument("continuum: advance_to(" + std::to_string(t_end) +
                                    ") does not lie after the current time " +
                                    std::to_string(t_now));
      const double span      = t_end - t_now;
      unsigned int n_outputs = 1;
      if (observer && interval > 0)
        n_outputs = std::max(1u, static_cast<unsigned int>(std::llround(span / interval)));
      // The load may have jumped since the last call: restore equilibrium with the viscous
      // strains held (the instantaneous response), then integrate.
      equilibrate(t_now);
      if (n_branches == 0)
        {
          // Elastic: a sequence of static solves, the velocity by differences.
          const double t0 = t_now;
          for (unsigned int k = 1; k <= n_outputs; ++k)
            {
              const double                  t = t0 + span * k / n_outputs;
              TrilinosWrappers::MPI::Vector old(y.block(0));
              t_now = t;
              equilibrate(t);
              ydot.block(0) = y.block(0);
              ydot.block(0) -= old;
              ydot.block(0) *= n_outputs / span;
              if (observer)
                observer(t);
            }
          return;
        }
      // IDA limits the steps per output interval (mxstep = 500, not settable through deal.II's
      // wrapper): report at least 100 times per call and hand every `stride`-th to the observer.
      const unsigned int stride   = std::max(1u, (100 + n_outputs - 1) / n_outputs);
      const double       sub_step = span / (n_outputs * stride);
      using IDA_t                 = SUNDIALS::IDA<TrilinosWrappers::MPI::BlockVector>;
      IDA_t::AdditionalData data(t_now,
                                 t_end,
                                 std::min(prm.initial_step, sub_step),
                                 sub_step,
                                 prm.minimum_step,
                                 prm.maximum_order,
                                 prm.max_nonlinear_iterations,
                                 0.0,
                                 prm.absolute_tolerance,
                                 prm.relative_tolerance,
                                 true,
                                 IDA_t::AdditionalData::none,
                                 IDA_t::AdditionalData::none);
      IDA_t                 ida(data, comm);
      ida.reinit_vector = [this](TrilinosWrappers::MPI::BlockVector &v) {
        v.reinit(partitioning, comm);
      };
      ida.residual = [this](const double t, const auto &yy, const auto &yp, auto &res) {
        return guarded([&] { residual(t, yy, yp, res, false); });
      };
      ida.setup_jacobian = [this](const double t, const auto &yy, const auto &, const double a) {
        return guarded([&] { setup_jacobian(t, yy, a); });
      };
      ida.solve_with_jacobian = [this](const auto &rhs, auto &dst, const double) {
        return guarded([&] { solve_jacobian(rhs, dst); });
      };
      ida.differential_components = [this]() {
        IndexSet diff(owned.size() + n_q_total);
        for (const auto i : q_owned)
          diff.add_index(owned.size() + i);
        diff.compress();
        return diff;
      };
      const double t_start = t_now;
      ida.output_step =
          [&](const double t, const auto &sol, const auto &sol_dot, const unsigned int) {
            // The first call reports the initial state, already seen by the caller.
            if (t <= t_start + 1e-12 * span)
              return;
            const long index = std::lround((t - t_start) / sub_step);
            if (!observer || index % stride != 0)
              return;
            y     = sol;
            ydot  = sol_dot;
            t_now = t;
            observer(t);
          };
      TrilinosWrappers::MPI::BlockVector y_work(y), yp_work(ydot);
      callback_error = nullptr;
      try
        {
          stats.time_steps += ida.solve_dae(y_work, yp_work);
        }
      catch (...)
        {
          if (callback_error)
            std::rethrow_exception(callback_error);
          throw;
        }
      y     = y_work;
      ydot  = yp_work;
      t_now = t_end;
    }

    double
    jacobian_consistency_error(const double a, const double h, const unsigned int seed)
    {
      std::mt19937 gen(seed + 7919 * Utilities::MPI::this_mpi_process(comm));
      std::uniform_real_distribution<double> d(-1.0, 1.0);
      TrilinosWrappers::MPI::BlockVector     v(partitioning, comm);
      for (const auto i : owned)
        v.block(0)[i] = homogeneous.is_constrained(i) ? 0.0 : d(gen);
      if (!std::isinf(a))
        for (const auto i : q_owned)
          v.block(1)[i] = d(gen);
      v.compress(VectorOperation::insert);
      const double                       yp_factor = std::isinf(a) ? 0.0 : a;
      TrilinosWrappers::MPI::BlockVector yy(y), yp(ydot), rp(partitioning, comm),
          rm(partitioning, comm), x(partitioning, comm);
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

    template <typename F>
    int
    guarded(F &&f)
    {
      try
        {
          f();
          return 0;
        }
      catch (...)
        {
          callback_error = std::current_exception();
          return -1;
        }
    }

    // ---------------------------------------------------------------- transfer operators
    // Every point is owned by exactly one rank (the lowest one whose locally owned cell holds
    // it), so a force is applied once and a value is reported once.
    std::vector<LocatedPoint>
    locate(const std::vector<Vec3> &points) const
    {
      GridTools::Cache<dim>     cache(tria, mapping);
      std::vector<LocatedPoint> located(points.size());
      const unsigned int        me = Utilities::MPI::this_mpi_process(comm);
      std::vector<unsigned int> owner(points.size(), numbers::invalid_unsigned_int);
      for (std::size_t p = 0; p < points.size(); ++p)
        {
          const Point<dim> x = to_point(points[p]);
          try
            {
              const auto found =
                  GridTools::find_active_cell_around_point(cache, x, located[p].cell, {}, 1e-10);
              if (found.first.state() != IteratorState::valid)
                continue;
              if (found.first->is_locally_owned())
                {
                  located[p].cell      = found.first;
                  located[p].reference = found.second;
                  owner[p]             = me;
                  continue;
                }
              // On a face shared with a ghost cell the search may return the ghost: try the
              // locally owned cells around the vertices of the cell it found.
              for (const unsigned int v : found.first->vertex_indices())
                for (const auto &c : cache.get_vertex_to_cell_map()[found.first->vertex_index(v)])
                  if (c->is_locally_owned() && owner[p] == numbers::invalid_unsigned_int)
                    {
                      const Point<dim> ref = mapping.transform_real_to_unit_cell(c, x);
                      if (GeometryInfo<dim>::is_inside_unit_cell(ref, 1e-10))
                        {
                          located[p].cell      = c;
                          located[p].reference = GeometryInfo<dim>::project_to_unit_cell(ref);
                          owner[p]             = me;
                        }
                    }
            }
          catch (const std::exception &)
            {
              // not in this rank's part of the mesh
            }
        }
      std::vector<unsigned int> global_owner(points.size());
      Utilities::MPI::min(owner, comm, global_owner);
      for (std::size_t p = 0; p < points.size(); ++p)
        {
          if (global_owner[p] == numbers::invalid_unsigned_int)
            throw std::invalid_argument("continuum: point (" + std::to_string(points[p][0]) + ", " +
                                        std::to_string(points[p][1]) + ", " +
                                        std::to_string(points[p][2]) + ") lies outside the mesh");
          located[p].owned = (global_owner[p] == me);
        }
      return located;
    }

    void
    apply_point_forces(const std::vector<Vec3> &points, const std::vector<Vec3> &forces)
    {
      if (points.size() != forces.size())
        throw std::invalid_argument("continuum: apply_point_forces needs one force per point");
      const auto                           located = locate(points);
      const unsigned int                   n       = fe.n_dofs_per_cell();
      Vector<double>                       local(n);
      std::vector<types::global_dof_index> dofs(n);
      point_load = 0;
      for (std::size_t p = 0; p < points.size(); ++p)
        if (located[p].owned)
          {
            const DoFHandler<dim>::active_cell_iterator cell(
                &tria, located[p].cell->level(), located[p].cell->index(), &dof_handler);
            for (unsigned int i = 0; i < n; ++i)
              local(i) = fe.shape_value(i, located[p].reference) *
                         forces[p][fe.system_to_component_index(i).first];
            cell->get_dof_indices(dofs);
            hanging.distribute_local_to_global(local, dofs, point_load);
          }
      point_load.compress(VectorOperation::add);
    }

    PointValues
    evaluate(const std::vector<Vec3> &points) const
    {
      const auto                           located = locate(points);
      const unsigned int                   n       = fe.n_dofs_per_cell();
      std::vector<types::global_dof_index> dofs(n);
      std::vector<double>                  values(6 * points.size(), 0.0);
      ghost_a = y.block(0);
      ghost_b = ydot.block(0);
      for (std::size_t p = 0; p < points.size(); ++p)
        if (located[p].owned)
          {
            const DoFHandler<dim>::active_cell_iterator cell(
                &tria, located[p].cell->level(), located[p].cell->index(), &dof_handler);
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < n; ++i)
              {
                const double       phi = fe.shape_value(i, located[p].reference);
                const unsigned int c   = fe.system_to_component_index(i).first;
                values[6 * p + c] += phi * ghost_a[dofs[i]];
                values[6 * p + 3 + c] += phi * ghost_b[dofs[i]];
              }
          }
      std::vector<double> total(values.size());
      Utilities::MPI::sum(values, comm, total);
      PointValues out;
      for (std::size_t p = 0; p < points.size(); ++p)
        {
          out.displacement.push_back({total[6 * p], total[6 * p + 1], total[6 * p + 2]});
          out.velocity.push_back({total[6 * p + 3], total[6 * p + 4], total[6 * p + 5]});
        }
      return out;
    }
  };

  // ======================================================================== public interface

  ViscoelasticSolid::ViscoelasticSolid(const Parameters &parameters, MPI_Comm comm)
  {
    parameters.validate();
    impl = std::make_unique<Impl>(parameters, comm);
  }

  ViscoelasticSolid::~ViscoelasticSolid() = default;

  void
  ViscoelasticSolid::add_dirichlet(const unsigned int        boundary_id,
                                   const std::array<bool, 3> components,
                                   VectorField               value)
  {
    impl->dirichlet.push_back({boundary_id, components, std::move(value)});
  }

  void
  ViscoelasticSolid::add_traction(const unsigned int boundary_id, TractionField traction)
  {
    impl->tractions[boundary_id] = std::move(traction);
  }

  void
  ViscoelasticSolid::set_body_force(VectorField force)
  {
    impl->body_force = std::move(force);
  }

  void
  ViscoelasticSolid::set_indenter(const ConeIndenter &indenter)
  {
    if (!(indenter.half_angle > 0 && indenter.half_angle < M_PI / 2))
      throw ContinuumInputError("Indenter half angle", "must lie in (0, 90) degrees");
    if (!(indenter.penalty > 0))
      throw ContinuumInputError("Contact penalty", "must be positive");
    impl->indenter = std::make_unique<ConeIndenter>(indenter);
  }

  void
  ViscoelasticSolid::set_pipette(const Pipette &pipette)
  {
    if (!(pipette.inner_radius > 0))
      throw ContinuumInputError("Pipette radius", "must be positive");
    if (impl->prm.geometry == "ball" && !(pipette.inner_radius < impl->prm.ball_radius))
      throw ContinuumInputError("Pipette radius",
                                "R_p = " + std::to_string(pipette.inner_radius) +
                                    " is not smaller than the cell radius " +
                                    std::to_string(impl->prm.ball_radius) +
                                    ": the cell would be swallowed, not aspirated");
    if (!(pipette.penalty > 0))
      throw ContinuumInputError("Contact penalty", "must be positive");
    if (!(pipette.wall_thickness > 0))
      throw ContinuumInputError("Pipette wall thickness", "must be positive");
    if (pipette.lip == Pipette::Lip::rounded &&
        !(pipette.wall_length >= 0.5 * pipette.wall_thickness))
      throw ContinuumInputError("Pipette wall length", "must be at least half the wall thickness");
    impl->pipette = std::make_unique<Pipette>(pipette);
  }

  void
  ViscoelasticSolid::setup()
  {
    impl->make_grid();
    impl->setup_system();
    impl->t_now = 0;
    impl->equilibrate(0.0);
  }

  void
  ViscoelasticSolid::advance_to(const double                       t,
                                const double                       output_interval,
                                const std::function<void(double)> &observer)
  {
    impl->advance_to(t, output_interval, observer);
  }

  void
  ViscoelasticSolid::apply_point_forces(const std::vector<Vec3> &points,
                                        const std::vector<Vec3> &forces)
  {
    impl->apply_point_forces(points, forces);
  }

  PointValues
  ViscoelasticSolid::evaluate(const std::vector<Vec3> &points) const
  {
    return impl->evaluate(points);
  }

  double
  ViscoelasticSolid::time() const
  {
    return impl->t_now;
  }

  Vec3
  ViscoelasticSolid::boundary_reaction(const unsigned int boundary_id) const
  {
    auto                              &m = *impl;
    TrilinosWrappers::MPI::BlockVector res(m.partitioning, m.comm);
    m.residual(m.t_now, m.y, m.ydot, res, true);
    const IndexSet dofs = DoFTools::extract_boundary_dofs(
        m.dof_handler, ComponentMask(), {static_cast<types::boundary_id>(boundary_id)});
    double f[3] = {0, 0, 0};
    for (const auto i : dofs)
      if (m.owned.is_element(i))
        f[m.owned_component[m.owned.index_within_set(i)]] += res.block(0)[i];
    double g[3];
    Utilities::MPI::sum(f, m.comm, g);
    return {g[0], g[1], g[2]};
  }

  Vec3
  ViscoelasticSolid::indenter_force() const
  {
    auto &m = *impl;
    if (!m.indenter)
      return {0, 0, 0};
    TrilinosWrappers::MPI::BlockVector res(m.partitioning, m.comm);
    Tensor<1, dim>                     f;
    m.residual(m.t_now, m.y, m.ydot, res, false, &f, nullptr);
    return to_vec(Utilities::MPI::sum(f, m.comm));
  }

  Vec3
  ViscoelasticSolid::pipette_rim_force() const
  {
    return pipette_contact().force;
  }

  PipetteContact
  ViscoelasticSolid::pipette_contact() const
  {
    auto          &m = *impl;
    PipetteContact c;
    if (!m.pipette)
      return c;
    TrilinosWrappers::MPI::BlockVector res(m.partitioning, m.comm);
    m.residual(m.t_now, m.y, m.ydot, res, false, nullptr, &c);
    double f[3] = {c.force[0], c.force[1], c.force[2]}, g[3];
    Utilities::MPI::sum(f, m.comm, g);
    c.force        = {g[0], g[1], g[2]};
    c.wall_force   = Utilities::MPI::sum(c.wall_force, m.comm);
    c.lip_force    = Utilities::MPI::sum(c.lip_force, m.comm);
    c.max_depth    = Utilities::MPI::max(c.max_depth, m.comm);
    c.max_traction = Utilities::MPI::max(c.max_traction, m.comm);
    return c;
  }

  Vec3
  ViscoelasticSolid::total_point_load() const
  {
    auto  &m    = *impl;
    double f[3] = {0, 0, 0};
    for (const auto i : m.owned)
      f[m.owned_component[m.owned.index_within_set(i)]] += m.point_load[i];
    double g[3];
    Utilities::MPI::sum(f, m.comm, g);
    return {g[0], g[1], g[2]};
  }

  double
  ViscoelasticSolid::point_load_dot_displacement() const
  {
    return impl->point_load * impl->y.block(0);
  }

  std::pair<double, double>
  ViscoelasticSolid::l2_error(const VectorField &exact) const
  {
    auto         &m = *impl;
    QGauss<dim>   qf(m.prm.degree + 3);
    FEValues<dim> fv(
        m.mapping, m.fe, qf, update_values | update_quadrature_points | update_JxW_values);
    m.ghost_a = m.y.block(0);
    std::vector<Tensor<1, dim>> u(qf.size());
    double                      e2 = 0, n2 = 0;
    for (const auto &cell : m.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[m.disp].get_function_values(m.ghost_a, u);
          for (unsigned int q = 0; q < qf.size(); ++q)
            {
              const Tensor<1, dim> ue = to_tensor(exact(to_vec(fv.quadrature_point(q)), m.t_now));
              e2 += (u[q] - ue).norm_square() * fv.JxW(q);
              n2 += ue.norm_square() * fv.JxW(q);
            }
        }
    return {std::sqrt(Utilities::MPI::sum(e2, m.comm)), std::sqrt(Utilities::MPI::sum(n2, m.comm))};
  }

  void
  ViscoelasticSolid::interpolate_displacement(const VectorField &u)
  {
    auto         &m = *impl;
    FieldFunction f(u);
    f.set_time(m.t_now);
    TrilinosWrappers::MPI::Vector v(m.owned, m.comm);
    VectorTools::interpolate(m.mapping, m.dof_handler, f, v);
    m.hanging.distribute(v);
    m.y.block(0)    = v;
    m.ydot.block(0) = 0;
  }

  double
  ViscoelasticSolid::jacobian_consistency_error(const double       alpha,
                                                const double       h,
                                                const unsigned int seed)
  {
    return impl->jacobian_consistency_error(alpha, h, seed);
  }

  std::array<double, 6>
  ViscoelasticSolid::average_stress() const
  {
    auto &m = *impl;
    // sigma at the quadrature points, recomputed from u and q the same way as in the residual
    FEValues<dim> fv(m.mapping, m.fe, m.quadrature, update_gradients | update_JxW_values);
    m.ghost_a = m.y.block(0);
    std::vector<Tensor<2, dim>> grad(m.quadrature.size());
    SymmetricTensor<2, dim>     sum;
    double                      volume = 0;
    for (const auto &cell : m.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[m.disp].get_function_gradients(m.ghost_a, grad);
          for (unsigned int q = 0; q < m.quadrature.size(); ++q)
            {
              const SymmetricTensor<2, dim> s = m.cauchy_stress(grad[q], m.branch_strains(cell, q));
              sum += s * fv.JxW(q);
              volume += fv.JxW(q);
            }
        }
    sum    = Utilities::MPI::sum(sum, m.comm);
    volume = Utilities::MPI::sum(volume, m.comm);
    return {sum[0][0] / volume,
            sum[1][1] / volume,
            sum[2][2] / volume,
            sum[0][1] / volume,
            sum[0][2] / volume,
            sum[1][2] / volume};
  }

  void
  ViscoelasticSolid::output_results(const std::string &directory, const std::string &basename) const
  {
    auto &m = *impl;
    std::filesystem::create_directories(directory);
    m.ghost_a = m.y.block(0);
    // Cell averages of strain and stress (xx yy zz xy xz yz): what a reader plots per element.
    const char                *names[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
    std::vector<Vector<float>> strain(6, Vector<float>(m.tria.n_active_cells()));
    std::vector<Vector<float>> stress(6, Vector<float>(m.tria.n_active_cells()));
    FEValues<dim> fv(m.mapping, m.fe, m.quadrature, update_gradients | update_JxW_values);
    std::vector<Tensor<2, dim>> grad(m.quadrature.size());
    for (const auto &cell : m.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[m.disp].get_function_gradients(m.ghost_a, grad);
          SymmetricTensor<2, dim> e_avg, s_avg;
          double                  vol = 0;
          for (unsigned int q = 0; q < m.quadrature.size(); ++q)
            {
              // strain: eps (small) or Green-Lagrange E (finite); stress: Cauchy
              const SymmetricTensor<2, dim> s = m.cauchy_stress(grad[q], m.branch_strains(cell, q));
              e_avg += m.strain_of(grad[q]) * fv.JxW(q);
              s_avg += s * fv.JxW(q);
              vol += fv.JxW(q);
            }
          for (unsigned int c = 0; c < 6; ++c)
            {
              strain[c][cell->active_cell_index()] =
                  static_cast<float>(e_avg.access_raw_entry(c) / vol);
              stress[c][cell->active_cell_index()] =
                  static_cast<float>(s_avg.access_raw_entry(c) / vol);
            }
        }
    DataOut<dim> data_out;
    data_out.attach_dof_handler(m.dof_handler);
    std::vector<DataComponentInterpretation::DataComponentInterpretation> vec(
        dim, DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(
        m.ghost_a, std::vector<std::string>(dim, "displacement"), DataOut<dim>::type_dof_data, vec);
    for (unsigned int c = 0; c < 6; ++c)
      {
        data_out.add_data_vector(
            strain[c], std::string("strain_") + names[c], DataOut<dim>::type_cell_data);
        data_out.add_data_vector(
            stress[c], std::string("stress_") + names[c], DataOut<dim>::type_cell_data);
      }
    data_out.build_patches(m.mapping);
    DataOutBase::DataOutFilter filter(DataOutBase::DataOutFilterFlags(true, true));
    data_out.write_filtered_data(filter);
    const std::string h5 = basename + "_" + Utilities::int_to_string(m.output_counter++, 4) + ".h5";
    data_out.write_hdf5_parallel(filter, directory + "/" + h5, m.comm);
    m.xdmf_entries.push_back(data_out.create_xdmf_entry(filter, h5, m.t_now, m.comm));
    data_out.write_xdmf_file(m.xdmf_entries, directory + "/" + basename + ".xdmf", m.comm);
  }

  unsigned long
  ViscoelasticSolid::n_dofs() const
  {
    return impl->dof_handler.n_dofs();
  }

  unsigned long
  ViscoelasticSolid::n_cells() const
  {
    return impl->tria.n_global_active_cells();
  }

  unsigned long
  ViscoelasticSolid::n_internal_variables() const
  {
    return impl->n_q_total;
  }

  const SolverStatistics &
  ViscoelasticSolid::statistics() const
  {
    return impl->stats;
  }

  void
  ViscoelasticSolid::reset_statistics()
  {
    impl->stats = SolverStatistics();
  }
} // namespace cellmech::continuum
