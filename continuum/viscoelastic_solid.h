#pragma once
// Finite-element viscoelastic solid (generalized Maxwell; small strain, or finite strain with a
// neo-Hookean elastic part), quasi-static, on a parallel::distributed::Triangulation; time
// integration by SUNDIALS IDA, linear algebra by Trilinos.
//
// The unknowns form one index-1 DAE  F(t, y, y') = 0  with y = (u, q):
//   F_u = int B^T sigma(u, q) - f_ext(t)       (algebraic: equilibrium, no inertia)
//   F_q = q' - (dev eps(u) - q) / tau           (differential: viscous strains per quadrature
//   point)
// IDA (variable-order BDF) integrates it with adaptive steps; the Newton matrix
//   J = dF/dy + alpha dF/dy'
// is reduced exactly to the displacement block by eliminating q point by point, which leaves the
// elasticity operator with the algorithmic shear modulus G_inf + sum G_k alpha tau_k/(1+alpha
// tau_k) (see docs/continuum.md). That matrix is SPD and goes to CG + ML AMG with the rigid-body
// modes.
//
// The class is the coupling interface as well (advance_to, apply_point_forces, evaluate); it
// knows nothing about particles. The header is light (pimpl) so that cases compile quickly.
#include "continuum/material.h"

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <mpi.h>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::continuum
{
  using Vec3 = std::array<double, 3>;

  struct Parameters
  {
    // Geometry
    std::string                 geometry = "block"; ///< block | ball
    Vec3                        block_min{0, 0, 0}, block_max{1, 1, 1};
    std::array<unsigned int, 3> subdivisions{1, 1, 1};
    Vec3                        ball_center{0, 0, 0};
    double                      ball_radius = 1.0;
    double flattening_fraction      = 0.0; ///< contact patch radius / R of a cell resting on a dish
    unsigned int global_refinements = 0;
    Vec3         refinement_center{0, 0, 0};
    double       refinement_radius = 0.0;
    unsigned int local_refinements = 0;
    /// Edge of the finest cells, those around the refinement centre (contact penalties scale
    /// with it).
    double
    finest_cell_size() const;
    // Discretization
    unsigned int degree             = 1;
    bool         reduced_volumetric = false; ///< selective reduced integration (locking-free)
    unsigned int face_quadrature    = 0; ///< Gauss points per direction on loaded faces; 0: p + 1
    /// Total Lagrangian finite strain: S = G_inf (I - C^-1) + lambda ln J C^-1 (lambda = K -
    /// 2 G_inf / 3) + sum_k 2 G_k (dev E - q_k), dq_k/dt = (dev E - q_k) / tau_k, E = (C - I)/2.
    bool     finite_strain = false;
    Material material;
    // Linear solver
    std::string  linear_solver             = "cg-amg"; ///< cg-amg | gmres-amg | direct
    double       linear_tolerance          = 1e-10;    ///< relative residual
    unsigned int max_linear_iterations     = 2000;
    unsigned int amg_coarse_size           = 2000; ///< ML "coarse: max size" (direct solve below)
    double       amg_aggregation_threshold = 1e-4;
    unsigned int amg_smoother_sweeps       = 2; ///< Chebyshev degree
    bool         amg_w_cycle               = false;
    // Time integration (IDA)
    double       relative_tolerance       = 1e-6;
    double       absolute_tolerance       = 1e-10; ///< on the viscous strains (dimensionless)
    double       initial_step             = 1e-4;
    double       minimum_step             = 1e-12;
    unsigned int maximum_order            = 5;
    unsigned int max_nonlinear_iterations = 10;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Reads the `Continuum` section; throws ContinuumInputError on bad values.
    void
    parse_parameters(dealii::ParameterHandler &prm);
    void
    validate() const;
  };

  using VectorField   = std::function<Vec3(const Vec3 &x, double t)>;
  using TractionField = std::function<Vec3(const Vec3 &x, const Vec3 &normal, double t)>;

  /// Rigid cone pressed along -z with its apex at `apex(t)`; frictionless penalty contact with
  /// the boundary faces listed in `boundary_ids`.
  ///
  /// `linearized` (default): the small-strain (Signorini) contact of Sneddon's theory, a vertical
  /// gap between the surface height z + u_z and the cone flank at the point's reference radius,
  /// force along -z. Otherwise the gap is the normal distance of the displaced point x + u to the
  /// flank: radial displacements move surface points under deeper parts of the cone, a
  /// finite-deformation effect outside Sneddon's theory (Hay et al. 1999) that made the 70-degree
  /// indentation of docs/continuum.md 4 % stiffer.
  /// Declares `Contact gap` (linearized | deformed) in the current subsection: the gap
  /// convention of the cone and pipette contacts (ConeIndenter::linearized, Pipette::linearized).
  void
  declare_contact_gap_parameter(dealii::ParameterHandler &prm);
  /// Whether the `Contact gap` of the current subsection is `linearized`.
  bool
  contact_gap_is_linearized(const dealii::ParameterHandler &prm);

  struct ConeIndenter
  {
    std::function<Vec3(double t)> apex;
    double                        half_angle = 0.0; ///< rad
    double                        penalty    = 0.0; ///< [pressure / length]
    std::vector<unsigned int>     boundary_ids;
    bool                          linearized = true;
  };

  /// Holding pipette along +z (axis through `axis_point`), mouth at z = mouth_z, inner radius
  /// R_p, wall thickness w. Suction pressure acts on the surface inside the mouth (decided in the
  /// reference configuration). Frictionless penalty contact with the pipette depends on `lip`:
  ///  - `flat`: the rim only, the plane z = mouth_z on the annulus R_p < r < R_p + w, along -z
  ///    (no inner-wall contact).
  ///  - `rounded`: the wall's cross-section in the (r, z) half-plane is a capsule, the segment
  ///    from (R_p + w/2, mouth_z + w/2) to (R_p + w/2, mouth_z + wall_length) with radius w/2 (a
  ///    fire-polished lip); its lowest point touches z = mouth_z and its inner side is r = R_p.
  ///    One smooth normal covers the rim and the inner wall (rounded_lip_gap).
  /// With `linearized` (default, small strain) the radial position is the reference radius (flat)
  /// or the reference radius plus the radial displacement along the reference radial direction
  /// (rounded); otherwise the displaced point's radius and radial direction.
  struct Pipette
  {
    enum class Lip
    {
      flat,
      rounded
    };
    Vec3                            axis_point{0, 0, 0};
    double                          mouth_z        = 0.0;
    double                          inner_radius   = 0.0;
    double                          wall_thickness = 0.0;
    std::function<double(double t)> suction_pressure; ///< Delta P(t) >= 0 pulls into the pipette
    double                          penalty = 0.0;
    std::vector<unsigned int>       boundary_ids;
    bool                            linearized = true;
    Lip                             lip        = Lip::flat;
    /// Height of the capsule segment's top above the mouth (rounded lip), >= w/2.
    double wall_length = std::numeric_limits<double>::infinity();
  };

  /// Rounded lip in the (r, z) half-plane: gap g = |p - q| - w/2 of the point p = (r, z) with q
  /// the closest point of the capsule segment, and the unit normal (p - q)/|p - q| (components
  /// along the radial direction and z) that pushes the body out of the wall; g < 0 is
  /// penetration. `on_wall`: q lies above the lip's lowest circle centre (inner wall contact).
  struct LipGap
  {
    double gap      = 0;
    double normal_r = 0;
    double normal_z = 0;
    bool   on_wall  = false;
  };
  LipGap
  rounded_lip_gap(const Pipette &pipette, double r, double z);

  /// Pipette contact measured on the current state (the penalty tractions integrated).
  struct PipetteContact
  {
    Vec3   force;            ///< net force of the rim/lip/wall on the body
    double wall_force   = 0; ///< magnitude of the force from inner-wall points (on_wall)
    double lip_force    = 0; ///< magnitude of the force from the lip or flat rim
    double max_depth    = 0; ///< deepest penetration at a contact quadrature point
    double max_traction = 0; ///< largest penalty traction eps * depth
  };

  struct PointValues
  {
    std::vector<Vec3> displacement, velocity;
  };

  struct SolverStatistics
  {
    std::vector<unsigned int> linear_iterations; ///< per linear solve
    unsigned int              jacobian_setups = 0;
    unsigned int              residuals       = 0;
    unsigned int              time_steps      = 0;
  };

  class ViscoelasticSolid
  {
  public:
    ViscoelasticSolid(const Parameters &parameters, MPI_Comm comm);
    ~ViscoelasticSolid();
    ViscoelasticSolid(const ViscoelasticSolid &) = delete;
    ViscoelasticSolid &
    operator=(const ViscoelasticSolid &) = delete;

    // --- loads and constraints (before setup(); values may depend on time) ---
    /// Block faces: 0 x-, 1 x+, 2 y-, 3 y+, 4 z-, 5 z+. Ball: 0 surface, 1 flat bottom.
    void
    add_dirichlet(unsigned int boundary_id, std::array<bool, 3> components, VectorField value);
    void
    add_traction(unsigned int boundary_id, TractionField traction);
    void
    set_body_force(VectorField force);
    void
    set_indenter(const ConeIndenter &indenter);
    void
    set_pipette(const Pipette &pipette);

    /// make_grid + setup_system + consistent initial state at t = 0.
    void
    setup();

    // --- coupling interface ---
    /// Integrate to time t. With observer and output_interval > 0 the observer sees the state
    /// (interpolated by IDA) every output_interval. Loads may change between calls; the next call
    /// starts from a consistent state (elastic jump, viscous strains continuous).
    void
    advance_to(double                             t,
               double                             output_interval = 0.0,
               const std::function<void(double)> &observer        = {});
    /// Point forces applied through the shape functions, sum_p N_i(x_p) F_p; they replace any
    /// earlier point forces and stay until replaced. Every rank passes the same list.
    void
    apply_point_forces(const std::vector<Vec3> &points, const std::vector<Vec3> &forces);
    /// u and du/dt at points (same list on every rank; result on every rank).
    PointValues
    evaluate(const std::vector<Vec3> &points) const;

    // --- measurements ---
    double
    time() const;
    /// Sum of the internal force int B^T sigma over the dofs of a boundary (the reaction on a
    /// boundary whose dofs are all constrained).
    Vec3
    boundary_reaction(unsigned int boundary_id) const;
    /// Net force of the cone on the body (penalty contact).
    Vec3
    indenter_force() const;
    /// Net force of the pipette rim (and, with a rounded lip, the inner wall) on the body.
    Vec3
    pipette_rim_force() const;
    /// Pipette contact forces split into lip and inner wall, deepest penetration.
    PipetteContact
    pipette_contact() const;
    /// Total of the current point-load vector N^T f, component by component.
    Vec3
    total_point_load() const;
    /// <N^T f, u> for the current displacement.
    double
    point_load_dot_displacement() const;
    /// || u_h - u ||_L2 and || u ||_L2 with a high-order quadrature.
    std::pair<double, double>
    l2_error(const VectorField &exact) const;
    /// Set u (and zero u') by interpolation; hanging-node constraints enforced. For tests and
    /// initial states.
    void
    interpolate_displacement(const VectorField &u);
    /// Consistency of the Newton matrix: for a random direction v = (v_u, v_q) (zero on the
    /// constrained rows), w = [F(y + h v, y' + alpha h v) - F(y - h v, y' - alpha h v)] / (2h) is
    /// the finite-difference Jacobian times v; returns |J^-1 w - v| / |v| with the solver's J^-1
    /// (alpha = infinity: the instantaneous matrix, v_q = 0). For tests.
    double
    jacobian_consistency_error(double alpha, double h, unsigned int seed);
    /// Volume-averaged stress (xx, yy, zz, xy, xz, yz); Cauchy stress with finite strain.
    std::array<double, 6>
    average_stress() const;

    /// Displacement, strain and stress to <directory>/<basename>_<counter>.h5 + .xdmf.
    void
    output_results(const std::string &directory, const std::string &basename) const;

    unsigned long
    n_dofs() const;
    unsigned long
    n_cells() const;
    unsigned long
    n_internal_variables() const;
    const SolverStatistics &
    statistics() const;
    void
    reset_statistics();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl;
  };
} // namespace cellmech::continuum
