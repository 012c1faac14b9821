// Mesh, degrees of freedom, constraints and the constant parts of the stiffness.
#include "continuum/solid_state.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/vector_tools.h>

#include <Epetra_CrsMatrix.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cellmech::continuum
{
  using namespace dealii;

  ViscoelasticSolid::Impl::Impl(const Parameters &p, MPI_Comm c)
      : prm(p)
      , comm(c)
      , tria(c)
      , fe(FE_Q<dim>(p.discretization.degree), dim)
      , dof_handler(tria)
      , mapping(1)
      , quadrature(p.discretization.degree + 1)
      , vol_quadrature(p.discretization.reduced_volumetric ? p.discretization.degree
                                                           : p.discretization.degree + 1)
      , face_quadrature(p.discretization.face_quadrature > 0 ? p.discretization.face_quadrature
                                                             : p.discretization.degree + 1)
      , law(p.material, p.discretization.finite_strain)
      , n_branches(static_cast<unsigned int>(p.material.branches.size()))
      , kappa(p.material.bulk())
      , linear_solver(p.linear_solver, p.discretization.degree)
  {
    const auto &sm = p.surface_membrane;
    if (sm.enabled)
      membrane = {true, sm.boundary_id, sm.shear_modulus, sm.area_modulus, {}};
  }

  // The integrators' IDA vectors go before the triangulation empties deal.II's vector pools
  // (WindowIntegrator::release_all).
  ViscoelasticSolid::Impl::~Impl()
  {
    window.reset();
    WindowIntegrator::release_all();
  }

  // ---------------------------------------------------------------- make_grid
  void
  ViscoelasticSolid::Impl::make_grid()
  {
    // A second setup() starts from an empty mesh: a distributed triangulation given a coarse grid
    // twice would keep the first p4est forest alive (and unbalance p4est's memory at exit).
    dof_handler.clear();
    tria.clear();
    count_mesh_built();
    if (prm.geometry.shape == "block")
      {
        GridGenerator::subdivided_hyper_rectangle(
            tria,
            std::vector<unsigned int>(prm.geometry.subdivisions.begin(),
                                      prm.geometry.subdivisions.end()),
            to_point(prm.geometry.block_min),
            to_point(prm.geometry.block_max),
            true);
        tria.refine_global(prm.geometry.global_refinements);
      }
    else
      {
        GridGenerator::hyper_ball(
            tria, to_point(prm.geometry.ball_center), prm.geometry.ball_radius);
        tria.refine_global(prm.geometry.global_refinements);
      }
    for (unsigned int r = 0; r < prm.geometry.local_refinements; ++r)
      {
        for (const auto &cell : tria.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            bool refine = cell->center().distance(to_point(prm.geometry.refinement_center)) <
                          prm.geometry.refinement_radius + 0.5 * cell->diameter();
            for (const auto &[centre, radius] : prm.geometry.extra_refinements)
              refine = refine ||
                       cell->center().distance(to_point(centre)) < radius + 0.5 * cell->diameter();
            if (refine)
              cell->set_refine_flag();
          }
        tria.execute_coarsening_and_refinement();
      }
    for (const auto &[centre, radius] : prm.geometry.nested_refinements)
      {
        for (const auto &cell : tria.active_cell_iterators())
          if (cell->is_locally_owned() &&
              cell->center().distance(to_point(centre)) < radius + 0.5 * cell->diameter())
            cell->set_refine_flag();
        tria.execute_coarsening_and_refinement();
      }
    if (prm.geometry.shape == "ball" && prm.geometry.flattening_fraction > 0)
      flatten_bottom();
    if (prm.geometry.vertex_map)
      map_vertices(prm.geometry.vertex_map);
    // A Dirichlet condition on a boundary the mesh does not have constrains nothing, and the body
    // floats, held at most by springs: a flat bottom narrower than the cells at the dish has no
    // face whose vertices all lie on it.
    for (const auto &bc : dirichlet)
      {
        unsigned int faces = 0;
        for (const auto &cell : tria.active_cell_iterators())
          if (cell->is_locally_owned())
            for (const auto &face : cell->face_iterators())
              if (face->at_boundary() && face->boundary_id() == bc.boundary_id)
                ++faces;
        if (Utilities::MPI::sum(faces, comm) > 0)
          continue;
        if (prm.geometry.shape == "ball" && bc.boundary_id == 1)
          throw ContinuumInputError(
              "Flattening fraction",
              "no face of the mesh lies on the flat bottom (boundary 1) that the displacement "
              "condition holds: its radius " +
                  std::to_string(prm.geometry.flattening_fraction * prm.geometry.ball_radius) +
                  " is too small for the cells at the dish; flatten more or refine there");
        throw ContinuumInputError("Boundary id",
                                  "the mesh has no face on boundary " +
                                      std::to_string(bc.boundary_id) +
                                      ", which a displacement condition names");
      }
  }

  // After every refinement: the manifolds go (the vertices alone describe the mapped body), and
  // a mapping that folds a cell over is refused, as the flattening's collapsed cells are.
  void
  ViscoelasticSolid::Impl::map_vertices(const std::function<Vec3(const Vec3 &)> &map)
  {
    std::vector<bool> done(tria.n_vertices(), false);
    for (const auto &cell : tria.active_cell_iterators())
      for (const unsigned int v : cell->vertex_indices())
        if (!done[cell->vertex_index(v)])
          {
            done[cell->vertex_index(v)] = true;
            Point<dim> &x               = cell->vertex(v);
            const Vec3  y               = map({x[0], x[1], x[2]});
            x                           = Point<dim>(y[0], y[1], y[2]);
          }
    tria.reset_all_manifolds();
    if (const unsigned int n = collapsed_cells(); n > 0)
      throw ContinuumInputError("Geometry",
                                "the reference shape's mapping leaves " + std::to_string(n) +
                                    " cells of the mesh without volume");
  }

  // A cell resting on a dish: vertices below the contact plane are moved onto it. Done after
  // all refinement so that the spherical manifold cannot pull them back; the geometry is then
  // described by the vertices alone (MappingQ1 everywhere).
  //
  // Moving them straight up flattens every cell of which more than its bottom face lay below the
  // plane (a contact wider than the lowest layer of cells): three edges of a vertex come to lie
  // in one plane, or the whole cell does. The Release library integrates such cells with zero or
  // negative weights without a word (deal.II's Debug build stops at them). Then the lower half
  // of the ball is compressed instead: at distance rho < a from the axis, heights between the
  // sphere's bottom z_b(rho) and the centre are mapped linearly onto [plane, centre], which is
  // monotone in z at every rho, continuous at rho = a (z_b(a) = plane) and leaves every cell its
  // volume. Meshes the straight move leaves valid keep it.
  void
  ViscoelasticSolid::Impl::flatten_bottom()
  {
    const double     R       = prm.geometry.ball_radius;
    const double     a       = prm.geometry.flattening_fraction * R;
    const Point<dim> c       = to_point(prm.geometry.ball_center);
    const double     plane_z = c[2] - std::sqrt(R * R - a * a);

    // Every vertex once, through the cells (a distributed mesh has no writable vertex list).
    auto for_each_vertex = [&](const auto &f) {
      std::vector<bool> done(tria.n_vertices(), false);
      for (const auto &cell : tria.active_cell_iterators())
        for (const unsigned int v : cell->vertex_indices())
          if (!done[cell->vertex_index(v)])
            {
              done[cell->vertex_index(v)] = true;
              f(cell->vertex_index(v), cell->vertex(v));
            }
    };
    std::vector<Point<dim>> original(tria.n_vertices());
    for_each_vertex([&](const unsigned int i, const Point<dim> &x) { original[i] = x; });
    auto move_vertices = [&](const auto &map) {
      for_each_vertex([&](const unsigned int i, Point<dim> &x) { x = map(original[i]); });
    };
    move_vertices([plane_z](Point<dim> x) {
      x[2] = std::max(x[2], plane_z);
      return x;
    });
    if (collapsed_cells() > 0)
      {
        move_vertices([&](Point<dim> x) {
          const double rho = std::hypot(x[0] - c[0], x[1] - c[1]);
          if (rho >= a || x[2] >= c[2])
            return x;
          const double bottom = c[2] - std::sqrt(R * R - rho * rho);
          const double scale  = (c[2] - plane_z) / (c[2] - bottom);
          x[2]                = std::max(plane_z, c[2] - (c[2] - x[2]) * scale);
          return x;
        });
        if (const unsigned int n = collapsed_cells(); n > 0)
          throw ContinuumInputError("Flattening fraction",
                                    std::to_string(prm.geometry.flattening_fraction) + " leaves " +
                                        std::to_string(n) +
                                        " cells of the ball's mesh without volume; flatten less");
      }
    for (const auto &cell : tria.active_cell_iterators())
      for (const auto &face : cell->face_iterators())
        if (face->at_boundary() && std::abs(face->center()[2] - plane_z) < 1e-10 * R)
          {
            bool flat = true;
            for (const unsigned int v : face->vertex_indices())
              flat = flat && std::abs(face->vertex(v)[2] - plane_z) < 1e-10 * R;
            if (flat)
              face->set_boundary_id(1);
          }
    tria.reset_all_manifolds();
  }

  // Cells (over all ranks) of which some vertex has a scaled Jacobian below 1e-3: the det of
  // the three edges leaving it (lexicographic numbering, vertex = i + 2 j + 4 k) over the product
  // of their lengths; 1 for a cube, 0 where the edges lie in one plane.
  unsigned int
  ViscoelasticSolid::Impl::collapsed_cells() const
  {
    unsigned int collapsed = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        double worst = 1;
        for (unsigned int v = 0; v < GeometryInfo<dim>::vertices_per_cell; ++v)
          {
            Tensor<2, dim> edges;
            double         lengths = 1;
            for (unsigned int d = 0; d < dim; ++d)
              {
                const Tensor<1, dim> e = cell->vertex(v | (1u << d)) - cell->vertex(v & ~(1u << d));
                for (unsigned int k = 0; k < dim; ++k)
                  edges[k][d] = e[k];
                lengths *= e.norm();
              }
            worst = std::min(worst, lengths > 0 ? determinant(edges) / lengths : -1.0);
          }
        if (worst < 1e-3)
          ++collapsed;
      }
    return Utilities::MPI::sum(collapsed, comm);
  }

  // ---------------------------------------------------------------- setup_system
  void
  ViscoelasticSolid::Impl::build_constraints(AffineConstraints<double> &c,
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

  bool
  ViscoelasticSolid::Impl::constant_dirichlet() const
  {
    return std::none_of(
        dirichlet.begin(), dirichlet.end(), [](const auto &bc) { return bc.time_dependent; });
  }

  void
  ViscoelasticSolid::Impl::update_constraints(const double t)
  {
    if (t == constraints_time)
      return;
    // Values that ignore time give the same constraints at every t: built once.
    if (constant_dirichlet() && !std::isnan(constraints_time))
      return;
    build_constraints(constraints_t, false, t);
    constraints_time   = t;
    bool inhomogeneous = false;
    for (const auto i : owned_constrained)
      inhomogeneous = inhomogeneous || constraints_t.is_inhomogeneously_constrained(i);
    inhomogeneous_dirichlet = Utilities::MPI::logical_or(inhomogeneous, comm);
  }

  void
  ViscoelasticSolid::Impl::setup_system()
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

    point_map.reset(tria, mapping, comm);
    spring_map.reset(tria, mapping, comm);
    apply_material_weight();
    assemble_system();
    build_null_space();
  }

  // ---------------------------------------------------------------- assemble_system
  // The two constant parts of the stiffness: volumetric (K) and deviatoric per unit shear
  // modulus. Every Newton matrix is K_vol + G_alg(alpha) K_dev (+ contact), so nothing is
  // reassembled when IDA changes its step.
  void
  ViscoelasticSolid::Impl::assemble_system()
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
          // The material weight scales both parts; 2 w and w kappa are exact for w = 1.
          const double two_w = 2.0 * assembly_weight(cell), kw = assembly_weight(cell) * kappa;
          fv.reinit(cell);
          fvv.reinit(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              for (unsigned int i = 0; i < n; ++i)
                deps[i] = deviator(fv[disp].symmetric_gradient(i, q));
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j <= i; ++j)
                  kd(i, j) += two_w * (deps[i] * deps[j]) * fv.JxW(q);
            }
          for (unsigned int q = 0; q < vol_quadrature.size(); ++q)
            {
              for (unsigned int i = 0; i < n; ++i)
                div[i] = fvv[disp].divergence(i, q);
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j <= i; ++j)
                  kv(i, j) += kw * div[i] * div[j] * fvv.JxW(q);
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
    weigh_nodal_rows(K_vol);
    weigh_nodal_rows(K_dev);
    assemble_membrane_matrix();
    ++stiffness_version;
  }

  // Six rigid-body modes (three translations, three rotations) as the AMG near-null space;
  // with only the translations ML coarsens elasticity poorly and the iteration counts grow.
  void
  ViscoelasticSolid::Impl::build_null_space()
  {
    const Epetra_Map &map = K_vol.trilinos_matrix().DomainMap();
    null_space            = std::make_unique<Epetra_MultiVector>(map, 6, true);
    for_each_support_point([&](const unsigned int c, const auto dof, const Point<dim> &x) {
      const int lid = map.LID(static_cast<int>(dof));
      if (lid < 0)
        return;
      (*null_space)[c][lid] = 1.0;
      // rotation about z: (-y, x, 0); about x: (0, -z, y); about y: (z, 0, -x)
      (*null_space)[3][lid] = (c == 0) ? -x[1] : (c == 1) ? x[0] : 0.0;
      (*null_space)[4][lid] = (c == 1) ? -x[2] : (c == 2) ? x[1] : 0.0;
      (*null_space)[5][lid] = (c == 2) ? -x[0] : (c == 0) ? x[2] : 0.0;
    });
  }

  // The weight is a cell property: evaluated at the cell centres, stored by active cell index.
  // Under nodal_force weighting it is a nodal one as well: evaluated at the support point of
  // every owned dof (the three components of a node share it).
  void
  ViscoelasticSolid::Impl::apply_material_weight()
  {
    node_weight.reset();
    linear_solver.set_symmetric(true);
    if (!weight_function)
      {
        cell_weight.clear();
        return;
      }
    if (weighting == MaterialWeighting::nodal_force)
      {
        node_weight         = nodal_values(weight_function, "material weight");
        const double lowest = node_weight->min(), highest = node_weight->max();
        if (!(lowest > 0 && highest <= 1))
          throw std::invalid_argument("continuum: material weights from " + std::to_string(lowest) +
                                      " to " + std::to_string(highest) +
                                      " at the nodes; they must be in (0, 1]");
        linear_solver.set_symmetric(false);
      }
    cell_weight.assign(tria.n_active_cells(), 1.0);
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const Point<dim> c = cell->center();
          const double     w = weight_function({c[0], c[1], c[2]});
          // w = 0 would leave dofs without stiffness (a singular Newton matrix): the coupling
          // keeps a small floor instead.
          if (!(w > 0))
            throw std::invalid_argument("continuum: material weight " + std::to_string(w) +
                                        " at a cell centre; it must be positive");
          cell_weight[cell->active_cell_index()] = w;
        }
  }

  void
  ViscoelasticSolid::Impl::weigh_nodal_forces(MPIVector &v) const
  {
    if (node_weight)
      v.scale(*node_weight);
  }

  void
  ViscoelasticSolid::Impl::weigh_nodal_rows(TrilinosWrappers::SparseMatrix &matrix) const
  {
    if (node_weight)
      scale_rows(matrix, *node_weight);
  }

  void
  ViscoelasticSolid::Impl::scale_rows(TrilinosWrappers::SparseMatrix &matrix, const MPIVector &v)
  {
    // deal.II's wrapper has no row scaling; Epetra's LeftScale is it, on the owned rows, and
    // leaves the matrix's structure (hence the wrapper's view of it) as it was.
    auto                     &epetra = const_cast<Epetra_CrsMatrix &>(matrix.trilinos_matrix());
    const Epetra_MultiVector &w      = v.trilinos_vector();
    if (!epetra.RowMap().SameAs(w.Map()))
      throw std::logic_error("continuum: the nodal weights and the matrix rows differ in layout");
    if (epetra.LeftScale(*w(0)) != 0)
      throw std::runtime_error("continuum: Epetra could not scale the stiffness rows");
  }

  std::unique_ptr<MPIVector>
  ViscoelasticSolid::Impl::nodal_values(const std::function<double(const Vec3 &)> &f,
                                        const std::string                         &what) const
  {
    auto values = std::make_unique<MPIVector>(owned, comm);
    for_each_support_point([&](unsigned int, const auto dof, const Point<dim> &x) {
      if (!owned.is_element(dof))
        return;
      const double w = f({x[0], x[1], x[2]});
      if (!(w >= 0) || !std::isfinite(w))
        throw std::invalid_argument("continuum: " + what + " " + std::to_string(w) +
                                    " at a node; it must be finite and >= 0");
      (*values)[dof] = w;
    });
    values->compress(VectorOperation::insert);
    return values;
  }
} // namespace cellmech::continuum
