#pragma once
// Private to the continuum library: the state shared by the translation units that implement
// ViscoelasticSolid (system_setup.cc, assembly.cc, time_integration.cc, transfer_operators.cc,
// postprocessing.cc, checkpoint.cc, viscoelastic_solid.cc). Each of them defines the Impl members
// of its concern; this header only declares them.
#include "continuum/constitutive_law.h"
#include "continuum/contacts/contact_boundary.h"
#include "continuum/linear_solver.h"
#include "continuum/time_integration.h"
#include "continuum/transfer_operators.h"
#include "continuum/viscoelastic_solid.h"

#include <deal.II/base/data_out_base.h>
#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/fe_values_extractors.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_parallel_block_vector.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <Epetra_MultiVector.h>

#include <exception>
#include <limits>
#include <map>
#include <memory>

namespace dealii
{
  template <int dim, int spacedim>
  class FEFaceValues;
}

namespace cellmech::continuum
{
  constexpr int dim = 3;
  using BlockVector = dealii::TrilinosWrappers::MPI::BlockVector;
  using MPIVector   = dealii::TrilinosWrappers::MPI::Vector;
  using SymTensor   = dealii::SymmetricTensor<2, dim>;

  inline dealii::Point<dim>
  to_point(const Vec3 &v)
  {
    return dealii::Point<dim>(v[0], v[1], v[2]);
  }
  inline Vec3
  to_vec(const dealii::Tensor<1, dim> &t)
  {
    return {t[0], t[1], t[2]};
  }
  inline dealii::Tensor<1, dim>
  to_tensor(const Vec3 &v)
  {
    dealii::Tensor<1, dim> t;
    for (unsigned int d = 0; d < dim; ++d)
      t[d] = v[d];
    return t;
  }

  /// A VectorField as a deal.II Function (time through set_time).
  class FieldFunction : public dealii::Function<dim>
  {
  public:
    explicit FieldFunction(VectorField f)
        : dealii::Function<dim>(dim)
        , field(std::move(f))
    {
    }
    double
    value(const dealii::Point<dim> &p, const unsigned int component) const override
    {
      return field({p[0], p[1], p[2]}, this->get_time())[component];
    }
    void
    vector_value(const dealii::Point<dim> &p, dealii::Vector<double> &values) const override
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
    dealii::types::global_dof_index first = 0;
  };

  struct Dirichlet
  {
    unsigned int        boundary_id;
    std::array<bool, 3> components;
    VectorField         value;
    bool                time_dependent = true; ///< false: value ignores t
  };

  /// The surface-elastic membrane of set_surface_membrane (or the `Surface membrane`
  /// parameters).
  struct SurfaceMembrane
  {
    bool                                enabled       = false;
    unsigned int                        boundary_id   = 0;
    double                              shear_modulus = 0, area_modulus = 0;
    std::function<double(const Vec3 &)> weight; ///< of the reference position; empty: 1
  };

  /// A constraint on a measure of the boundary (its enclosed volume, its area) shared with
  /// another body (set_volume_coupling, set_area_coupling; shared_constraints.cc):
  /// M = M_o + M_s(u), M_s(u) = M_s0 + l . u, energy k (M - M0)^2 / (2 M0).
  struct SharedConstraint
  {
    std::function<double(const Vec3 &)> weight;
    Vec3                                origin{0, 0, 0}; ///< the volume's; unused by the area
    double                              stiffness = 0, target = 0, other = 0; ///< k, M0, M_o
    double                              reference_part = 0;                   ///< M_s0
    /// l = dM_s/du, the weighted first variation (rows condensed).
    MPIVector measure;
    /// The direction of the load -p b: b = l, or under nodal_force weighting the unweighted
    /// first variation weighted node by node after condensation, as the bulk's forces are.
    MPIVector     load;
    MPIVector     response; ///< J^-1 b of the matrix build `built_for`
    unsigned long built_for = 0;
    bool
    active() const
    {
      return stiffness > 0 && target > 0;
    }
    /// p = k (M_o + M_s(u) - M0) / M0 at the displacement u (owned).
    double
    conjugate(const MPIVector &u) const
    {
      return stiffness * (other + reference_part + (measure * u) - target) / target;
    }
  };

  /// What linear_window computes once per mesh and stiffness (linear_window.cc).
  struct LinearWindowCache
  {
    unsigned long    stiffness_version = 0;
    unsigned int     n = 0, nq = 0; ///< dofs per cell, quadrature points per cell
    std::vector<int> u_lid;         ///< per cell and dof: local index in ghost_a
    std::vector<dealii::types::global_dof_index> dofs;  ///< per cell and dof: global index
    std::vector<int>                             q_lid; ///< per cell and point: local index of q_0
    std::vector<double>                          bsym;  ///< per cell, point, component, dof
    std::vector<double>                          jxw_w; ///< per cell and point: JxW times w
    std::vector<MPIVector>                       history_load; ///< H_k of the q in `seen`
    BlockVector                                  seen;         ///< state the H_k belong to
    bool                                         history_valid = false;
  };

  struct ViscoelasticSolid::Impl
  {
    Impl(const Parameters &p, MPI_Comm c);
    ~Impl();

    Parameters                                        prm;
    MPI_Comm                                          comm;
    dealii::parallel::distributed::Triangulation<dim> tria;
    dealii::FESystem<dim>                             fe;
    dealii::DoFHandler<dim>                           dof_handler;
    dealii::MappingQ<dim>                             mapping;
    dealii::QGauss<dim>                               quadrature, vol_quadrature;
    dealii::QGauss<dim - 1>                           face_quadrature;
    const dealii::FEValuesExtractors::Vector          disp{0};
    ConstitutiveLaw                                   law;
    unsigned int                                      n_branches;
    double                                            kappa;
    dealii::IndexSet                                  owned, relevant, q_owned;
    std::vector<dealii::IndexSet>                     partitioning;
    dealii::AffineConstraints<double>                 hanging, homogeneous, constraints_t;
    double constraints_time = std::numeric_limits<double>::quiet_NaN();
    /// Some owned dof of constraints_t has a nonzero value (on any rank). The condensed matrices
    /// have lost the columns of the constrained dofs, so a product K u is the bulk's force only
    /// where those values are zero: the linear window's shortcut needs them so.
    bool                                         inhomogeneous_dirichlet = false;
    std::vector<dealii::types::global_dof_index> owned_constrained;
    std::vector<unsigned char>                   owned_component;
    dealii::TrilinosWrappers::SparseMatrix       K_vol, K_dev, system_matrix;
    SurfaceMembrane                              membrane;
    /// The membrane's stiffness (constant: linear); allocated only with a membrane.
    dealii::TrilinosWrappers::SparseMatrix K_surf;
    std::unique_ptr<Epetra_MultiVector>    null_space;
    LinearSolver                           linear_solver;
    double                                 alpha = 0;
    /// What system_matrix and its preconditioner were last built for: alpha and the stiffness
    /// version (bumped when K_vol, K_dev are reassembled). NaN: nothing reusable.
    double        matrix_alpha      = std::numeric_limits<double>::quiet_NaN();
    unsigned long matrix_version    = 0;
    unsigned long stiffness_version = 0;
    /// Bumped whenever system_matrix is rebuilt (what VolumeCoupling::response was solved for).
    unsigned long matrix_builds = 0;
    /// G_alg and stiffness version the AMG hierarchy was built for (NaN: not reusable), and
    /// whether a hierarchy built for a nearby G_alg may serve (advance_window only).
    double        preconditioner_g       = std::numeric_limits<double>::quiet_NaN();
    unsigned long preconditioner_version = 0;
    bool          lag_preconditioner     = false;
    /// The entries (row by row) of the matrix a kept hierarchy was built from: with a contact
    /// the matrix depends on the state of the Newton iterate that built it, so a checkpoint
    /// stores the entries, and the restart builds the writer's hierarchy from them.
    std::vector<double> preconditioner_matrix_entries;
    /// The state before the advance in progress, kept while failure_state_path is set by the
    /// advances that change the state in place before they may fail; `kept` false: a failure
    /// leaves the current state good (the linear window changes it only once its solve is done).
    struct GoodState
    {
      bool        kept = false;
      double      t    = 0;
      BlockVector y, ydot;
      MPIVector   point_load;
    };
    std::string       failure_state_path;
    GoodState         last_good;
    BlockVector       y, ydot;
    MPIVector         point_load;
    mutable MPIVector ghost_a, ghost_b;
    MPIVector         u_lin; ///< ghosted: where the finite-strain tangent was taken
    BlockVector       y_lin; ///< the same state with its branch strains
    dealii::CellDataStorage<dealii::Triangulation<dim>::cell_iterator, QPointHistory> history;
    dealii::types::global_dof_index                                                   n_q_total = 0;
    double                                                                            t_now     = 0;
    std::vector<Dirichlet>                                                            dirichlet;
    std::map<unsigned int, TractionField>                                             tractions;
    VectorField                                                                       body_force;
    std::vector<std::shared_ptr<ContactBoundary>>                                     contacts;
    std::function<double(const Vec3 &)> weight_function;
    MaterialWeighting                   weighting = MaterialWeighting::stiffness;
    std::vector<double>                 cell_weight; ///< by active cell index; empty: all 1
    /// nodal_force weighting: w at each owned dof's support point (empty otherwise).
    std::unique_ptr<MPIVector> node_weight;
    /// nodal_force weighting with a weighted surface membrane: its weight at each owned dof's
    /// support point (empty otherwise; then the membrane is weighted at its quadrature points).
    std::unique_ptr<MPIVector> membrane_node_weight;
    mutable PointMap           point_map;
    /// Point springs (set_point_springs): F_u += sum_p kappa_p N_p^T (N_p u - anchor_p).
    std::vector<Vec3>   spring_points, spring_anchors;
    std::vector<double> spring_stiffness;
    PointMap            spring_map;
    SharedConstraint    volume, area;
    /// Set by anything that changes the equilibrium other than time: the next window starts
    /// from a re-equilibrated state with a re-initialised integrator.
    bool                              loads_changed = true;
    std::unique_ptr<WindowIntegrator> window;
    /// Off only to check that skipping a rebuild leaves the results unchanged.
    bool                                   reuse_preconditioner = true;
    SolverStatistics                       stats;
    mutable std::vector<dealii::XDMFEntry> xdmf_entries;
    mutable unsigned int                   output_counter = 0;
    std::exception_ptr                     callback_error;

    // system_setup.cc
    void
    make_grid();
    void
    flatten_bottom();
    void
    map_vertices(const std::function<Vec3(const Vec3 &)> &map);
    unsigned int
    collapsed_cells() const;
    void
    build_constraints(dealii::AffineConstraints<double> &c,
                      bool                               homogeneous_values,
                      double                             t) const;
    /// No displacement condition depends on time (all added with time_dependent = false).
    bool
    constant_dirichlet() const;
    void
    update_constraints(double t);
    void
    setup_system();
    void
    assemble_system();
    void
    build_null_space();
    /// f(component, dof, support point) for every dof of every locally owned cell (a dof on
    /// several cells comes once per cell).
    template <typename F>
    void
    for_each_support_point(F f) const
    {
      dealii::Quadrature<dim> support(fe.get_unit_support_points());
      dealii::FEValues<dim>   fv(mapping, fe, support, dealii::update_quadrature_points);
      std::vector<dealii::types::global_dof_index> dofs(fe.n_dofs_per_cell());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fv.reinit(cell);
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < dofs.size(); ++i)
              f(fe.system_to_component_index(i).first, dofs[i], fv.quadrature_point(i));
          }
    }
    void
    apply_material_weight();
    /// The cell's material weight (its centre value, also under nodal_force weighting, where
    /// it serves the stress output only).
    template <typename CellIterator>
    double
    weight(const CellIterator &cell) const
    {
      return cell_weight.empty() ? 1.0 : cell_weight[cell->active_cell_index()];
    }
    /// The factor of a cell's bulk stress in the assembly: its weight, or 1 where the weight
    /// goes onto the assembled nodal forces instead (nodal_force).
    template <typename CellIterator>
    double
    assembly_weight(const CellIterator &cell) const
    {
      return node_weight ? 1.0 : weight(cell);
    }
    /// Under nodal_force weighting, v_i *= w_i on the owned entries; nothing otherwise.
    void
    weigh_nodal_forces(MPIVector &v) const;
    /// Under nodal_force weighting, the rows of an assembled bulk matrix times w; nothing
    /// otherwise.
    void
    weigh_nodal_rows(dealii::TrilinosWrappers::SparseMatrix &matrix) const;
    /// The rows of `matrix` times the owned entries of `w`.
    static void
    scale_rows(dealii::TrilinosWrappers::SparseMatrix &matrix, const MPIVector &w);
    /// f at the support point of every owned dof (`what` names f in the error a negative or
    /// non-finite value gives).
    std::unique_ptr<MPIVector>
    nodal_values(const std::function<double(const Vec3 &)> &f, const std::string &what) const;

    // assembly.cc
    /// The branch strains q_k of quadrature point q in the state yy (`hist`: the cell's
    /// history, const or not).
    template <typename History>
    std::vector<SymTensor>
    branch_strains(const BlockVector &yy, const History &hist, const unsigned int q) const
    {
      std::vector<SymTensor> qs(n_branches);
      for (unsigned int k = 0; k < n_branches; ++k)
        for (unsigned int c = 0; c < 6; ++c)
          qs[k].access_raw_entry(c) = yy.block(1)[hist[q]->first + 6 * k + c];
      return qs;
    }
    std::vector<SymTensor>
    branch_strains(const dealii::Triangulation<dim>::cell_iterator &cell, unsigned int q) const;
    bool
    has_contact() const;
    bool
    face_has_loads(unsigned int boundary_id) const;
    void
    face_loads(const dealii::FEFaceValues<dim, dim>      &ffv,
               const std::vector<dealii::Tensor<1, dim>> &u_face,
               unsigned int                               boundary_id,
               double                                     t,
               dealii::Vector<double>                    *local,
               dealii::FullMatrix<double>                *matrix,
               std::vector<ContactTally>                 *tallies) const;
    template <typename CellIterator>
    bool
    membrane_face(const CellIterator &cell, const unsigned int f) const
    {
      return membrane.enabled && cell->face(f)->at_boundary() &&
             cell->face(f)->boundary_id() == membrane.boundary_id;
    }
    /// Adds `sign` int grad phi_i : sigma_s(grad u) dA of one membrane face to `local`
    /// (`grad`: grad u at the face quadrature points of `ffv`, which needs gradients).
    void
    membrane_forces(const dealii::FEFaceValues<dim, dim>      &ffv,
                    const std::vector<dealii::Tensor<2, dim>> &grad,
                    double                                     sign,
                    dealii::Vector<double>                    &local) const;
    void
    assemble_membrane_matrix();
    void
    residual(double                     t,
             const BlockVector         &yy,
             const BlockVector         &yp,
             BlockVector               &res,
             bool                       internal_only,
             std::vector<ContactTally> *tallies = nullptr);
    void
    assemble_contact_matrix(double t, const MPIVector &u);
    void
    assemble_finite_tangent(const BlockVector &yy, double g_alg);
    /// system_matrix = the Newton matrix at (t, yy) for G_alg: K_vol + G_alg K_dev (or the
    /// finite-strain tangent), contact, springs, surface membrane.
    void
    build_newton_matrix(double t, const BlockVector &yy, double g_alg);
    void
    setup_jacobian(double t, const BlockVector &yy, double a);
    void
    solve_jacobian(const BlockVector &b, BlockVector &x);
    double
    jacobian_consistency_error(double a, double h, unsigned int seed);

    // time_integration.cc
    void
    equilibrate(double t);
    void
    update_rates();
    void
    advance_to(double t_end, double interval, const std::function<void(double)> &observer);
    void
    advance_window(double dt);
    void
    backward_euler_window(double dt);

    // linear_window.cc
    std::unique_ptr<LinearWindowCache> linear_cache;
    bool
    linear_window_applies() const;
    void
    build_linear_window_cache();
    void
    linear_window_sweep(const MPIVector *u_new, double h);
    void
    linear_window(double dt);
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

    // shared_constraints.cc
    /// The value of a boundary measure's integrand at face point q (V: (X - o) . N / 3, A: 1),
    /// with its first variation in the cell's shape functions in `shape_part`.
    using BoundaryIntegrand = std::function<
        double(const dealii::FEFaceValues<dim> &, unsigned int q, dealii::Vector<double> &)>;
    /// c.load and c.reference_part: int w f dA and its first variation over the boundary.
    void
    build_boundary_load(SharedConstraint &c, const BoundaryIntegrand &integrand);
    /// l and V_s0 (A_s0) of the current mesh and weight.
    void
    build_volume_load();
    void
    build_area_load();
    /// v += sign * (-sum_c p_c l_c), the active shared constraints' load at the displacement u.
    void
    add_shared_constraint_loads(MPIVector &v, const MPIVector &u, double sign = 1) const;
    /// x = (J + sum_c (k_c / M0_c) l_c l_c^T)^-1 b for the current system_matrix J (Woodbury
    /// with the solver's J^-1; without an active shared constraint the plain solve); the
    /// iteration count.
    unsigned int
    solve_displacement(MPIVector &x, const MPIVector &b);

    // transfer_operators.cc
    void
    apply_point_forces(const std::vector<Vec3> &points, const std::vector<Vec3> &forces);
    PointValues
    evaluate(const std::vector<Vec3> &points) const;
    std::vector<InterpolationRow>
    interpolation_rows(const std::vector<Vec3> &points) const;
    /// The springs' part of F_u at the displacement in ghost_a.
    void
    add_spring_residual(MPIVector &res);
    /// The springs' part of the Newton matrix, sum_p kappa_p N_p^T N_p (before compress).
    void
    add_spring_matrix();

    // postprocessing.cc
    std::vector<ContactTally>
    contact_tallies() const;
    const ContactBoundary *
    find_contact(const std::string &name) const;

    // checkpoint.cc
    void
    write_checkpoint(const std::string &path) const;
    void
    read_checkpoint(const std::string &path);
    /// Whether the AMG hierarchy may serve a later window (setup_jacobian's conditions but the
    /// factor of two).
    bool
    preconditioner_reusable() const;
    /// The entries of system_matrix, row by row (one rank), and their inverse.
    std::vector<double>
    system_matrix_entries() const;
    void
    set_system_matrix_entries(const std::vector<double> &entries, const std::string &source);
    /// Keeps the current state as the last good one (failure_state_path set), or notes that
    /// the current state stays good (no copy), and, after a SolveFailure, puts the kept one back,
    /// saves it and returns what the message adds.
    void
    keep_good_state();
    void
    current_state_stays_good()
    {
      last_good.kept = false;
    }
    std::string
    save_good_state();
    /// The direct factorisation of a writer's matrix for alpha (small strain, no contact): it
    /// depends on alpha and the stiffness only, so the reader computes it again and keeps it
    /// for the windows of that alpha, as the writer did.
    void
    restore_factorisation(double alpha);
    /// The hierarchy of a writer's kept preconditioner, from the entries of its matrix.
    void
    rebuild_preconditioner(double g_alg, const std::vector<double> &entries);
  };
} // namespace cellmech::continuum
