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
// tau_k) (see docs/continuum.md), plus the constant stiffness of a surface membrane if one is set.
// That matrix is SPD and goes to CG + ML AMG with the rigid-body modes.
//
// The class is the coupling interface as well (advance_to, advance_window, apply_point_forces,
// evaluate, set_material_weight, contact switches, checkpoints); it knows nothing about
// particles. The header is light (pimpl) so that cases compile quickly; the implementation is
// spread over the files listed in solid_state.h (docs/architecture.md, section Continuum).
#include "continuum/contacts/obstacles.h"
#include "continuum/material.h"
#include "continuum/parameters.h"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mpi.h>
#include <string>
#include <vector>

namespace cellmech::continuum
{
  using VectorField   = std::function<Vec3(const Vec3 &x, double t)>;
  using TractionField = std::function<Vec3(const Vec3 &x, const Vec3 &normal, double t)>;

  class ContactBoundary;

  /// Pipette contact measured on the current state (the penalty tractions integrated).
  struct PipetteContact
  {
    Vec3   force;            ///< net force of the rim/lip/wall on the body
    double wall_force   = 0; ///< magnitude of the force from inner-wall points (on_wall)
    double lip_force    = 0; ///< magnitude of the force from the lip or flat rim
    double max_depth    = 0; ///< deepest penetration at a contact quadrature point
    double max_traction = 0; ///< largest penalty traction eps * depth
  };

  /// Where a material weight w(x) acts (set_material_weight).
  enum class MaterialWeighting
  {
    /// Each cell's stress and stiffness times w(cell centre): the energy-based blending of a
    /// coupling. The Newton matrix stays symmetric; where w varies, an affine field is not in
    /// equilibrium (a ghost force div(w sigma) = sigma grad w, Badia et al. 2008).
    stiffness,
    /// The assembled internal force of the bulk at each node times w(node), the stiffness rows
    /// alike: the force-based blending. Exact for an affine field wherever w varies (the
    /// unweighted internal force vanishes at every free node), at the price of a nonsymmetric
    /// Newton matrix (solved by KLU for Solver = direct, GMRES for the iterative solvers) and
    /// of a bulk that no energy describes. Small strain only. The surface membrane, contacts,
    /// point springs and shared constraints are not weighted by it.
    nodal_force
  };

  struct PointValues
  {
    std::vector<Vec3> displacement, velocity;
  };

  /// One row of the interpolation matrix N at a point: the nodes whose shape functions are
  /// nonzero there and their values, hanging nodes resolved into the nodes that constrain them.
  /// Component c of the displacement at the point is sum_k value[k] u_c(node[k]); a node is named
  /// by the global index of its x-component dof (the three components share the shape function).
  struct InterpolationRow
  {
    std::vector<std::uint64_t> nodes;
    std::vector<double>        values;
  };

  struct SolverStatistics
  {
    std::vector<unsigned int> linear_iterations; ///< per linear solve
    unsigned int              jacobian_setups = 0;
    unsigned int              residuals       = 0;
    unsigned int              time_steps      = 0;
    /// AMG hierarchies built or direct factorisations computed; a Newton matrix that equals the
    /// previous one (same alpha, same stiffness, no contact, small strain) reuses its
    /// preconditioner, and in advance_window a hierarchy serves while G_alg stays within a
    /// factor 2.
    unsigned int preconditioner_setups = 0;
    /// IDA integrators created: one per advance_to call; advance_window keeps one across
    /// windows and re-initialises it only after a load change.
    unsigned int integrator_setups = 0;
    /// (Re)starts of the window integrator, the first one included.
    unsigned int integrator_reinits = 0;
    unsigned int equilibrations     = 0; ///< consistent initialisations (elastic jumps)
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
    /// `time_dependent = false` promises that `value` ignores t: the constraints are then built
    /// once, not at every new time (and advance_window may take its linear shortcut).
    void
    add_dirichlet(unsigned int        boundary_id,
                  std::array<bool, 3> components,
                  VectorField         value,
                  bool                time_dependent = true);
    void
    add_traction(unsigned int boundary_id, TractionField traction);
    void
    set_body_force(VectorField force);
    /// Adds the cone as the contact named "indenter" (replacing an earlier one).
    void
    set_indenter(const ConeIndenter &indenter);
    /// Adds the pipette as the contact named "pipette" (replacing an earlier one).
    void
    set_pipette(const Pipette &pipette);
    /// Any obstacle behind the ContactBoundary interface (continuum/contacts/contact_boundary.h);
    /// one with the name of an existing contact replaces it. Contacts act in the order added.
    void
    add_contact(std::shared_ptr<ContactBoundary> contact);
    /// Switches a contact on or off (a disabled one exerts nothing); throws for an unknown name.
    /// Counts as a load change for advance_window.
    void
    set_contact_enabled(const std::string &name, bool enabled);
    /// Restricts a contact to the surface points whose reference position satisfies `region`
    /// (empty: everywhere on its boundaries). Counts as a load change for advance_window.
    void
    set_contact_region(const std::string &name, std::function<bool(const Vec3 &)> region);
    /// Material weight w (the coupling's 1 - alpha(x)), placed as `mode` says (branch strains
    /// evolve as before either way). Without it w = 1 and every result is as before. May be
    /// called before or after setup(); afterwards the stiffness is reassembled and the next
    /// advance re-establishes equilibrium.
    void
    set_material_weight(std::function<double(const Vec3 &)> weight,
                        MaterialWeighting                   mode = MaterialWeighting::stiffness);
    /// Linear surface elasticity on `boundary_id` (docs/continuum.md, Surface membrane): surface
    /// strain eps_s = P eps P (P = I - n n, n the reference normal), surface stress
    /// sigma_s = w (2 mu_s dev_s eps_s + K_s tr(eps_s) P), purely elastic. `weight` w(X) >= 0 of
    /// the reference position scales the moduli pointwise (the coupling passes 1 - alpha; empty:
    /// 1; w = 0 contributes nothing). Replaces the `Surface membrane` parameters and an earlier
    /// call. After setup() it counts as a stiffness change (reassembled, re-equilibrated next).
    void
    set_surface_membrane(unsigned int                        boundary_id,
                         double                              shear_modulus,
                         double                              area_modulus,
                         std::function<double(const Vec3 &)> weight = {});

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
    /// Integrate over one coupling window [time(), time() + dt]. One IDA integrator serves
    /// consecutive windows: while the loads are unchanged it continues its BDF history, step
    /// and order across the window end (the same integration as one advance_to over all
    /// windows, up to IDA's interpolation at the window ends). After a load change (point
    /// forces, contact switches, material weight, interpolate_displacement) the state is first
    /// re-equilibrated (elastic jump) and IDA re-initialised in place (IDAReInit); time-dependent
    /// Dirichlet values, tractions and obstacles are part of the residual and need nothing.
    void
    advance_window(double dt);
    /// Point forces applied through the shape functions, sum_p N_i(x_p) F_p; they replace any
    /// earlier point forces and stay until replaced. Every rank passes the same list.
    void
    apply_point_forces(const std::vector<Vec3> &points, const std::vector<Vec3> &forces);
    /// Springs from points of the body to anchors: the force kappa_p (anchor_p - u(x_p)) acts at
    /// each point, with its stiffness in the Newton matrix (a Robin condition at points, which
    /// keeps a staggered coupling stable where the same force as an explicit point load would
    /// not be). They replace earlier springs and stay until replaced; an empty list removes
    /// them. Counts as a stiffness change. Every rank passes the same lists.
    void
    set_point_springs(const std::vector<Vec3> &points, const std::vector<double> &stiffness);
    /// New anchors of the current springs (same order); counts as a load change.
    void
    set_point_spring_anchors(const std::vector<Vec3> &anchors);
    /// sum_p kappa_p (anchor_p - u(x_p)) for the current displacement: the springs' total force
    /// on the body.
    Vec3
    point_spring_force() const;
    /// A volume constraint shared with another body (the particle patch of a coupled cell,
    /// docs/coupling.md): the solid's part of the enclosed volume is V_s = int w (x - o) . n da / 3
    /// over its boundary (w of the reference position, o the origin both parts take), taken to
    /// first order in u (small strain): V_s(u) = V_s0 + l . u with
    ///   l . u = int w [u . N + (div u) (X - o) . N - N . (grad u (X - o))] dA / 3
    /// (Nanson), which is int u . N dA for a closed boundary of weight one. The other body's
    /// part V_o joins it, and the energy
    /// k (V_o + V_s - V0)^2 / (2 V0) loads the surface with the pressure p = k (V - V0) / V0,
    /// through the load -p l. Its stiffness (k / V0) l l^T, of rank one, is in every Newton
    /// solve through the Sherman-Morrison formula on the solver's own J^-1. Call after setup();
    /// inactive until set_volume_coupling_state gives V0 > 0. Counts as a load change.
    void
    set_volume_coupling(std::function<double(const Vec3 &)> weight,
                        const Vec3                         &origin,
                        double                              stiffness);
    /// V_o and V0 (the same on every rank); counts as a load change.
    void
    set_volume_coupling_state(double other_volume, double target_volume);
    /// V_s(u) and its rate l . u' of the current state.
    std::pair<double, double>
    coupled_volume() const;
    /// p of the current state (0 without an active volume coupling).
    double
    coupled_volume_pressure() const;
    /// An area constraint shared with another body, built like the volume's: the solid's part
    /// of the membrane's area is A_s = int w da over its boundary (w of the reference
    /// position), to first order in u A_s(u) = A_s0 + m . u with
    ///   m . u = int w [div u - N . (grad u N)] dA,
    /// the tangential divergence. With the other body's part A_o the energy
    /// k (A_o + A_s - A0)^2 / (2 A0) loads the surface with the tension tau = k (A - A0) / A0,
    /// through the load -tau m, and its stiffness (k / A0) m m^T joins the volume's in every
    /// Newton solve (Woodbury). Call after setup(); inactive until set_area_coupling_state
    /// gives A0 > 0. Counts as a load change.
    void
    set_area_coupling(std::function<double(const Vec3 &)> weight, double stiffness);
    /// A_o and A0 (the same on every rank); counts as a load change.
    void
    set_area_coupling_state(double other_area, double target_area);
    /// A_s(u) and its rate m . u' of the current state.
    std::pair<double, double>
    coupled_area() const;
    /// tau of the current state (0 without an active area coupling).
    double
    coupled_area_tension() const;
    /// u and du/dt at points (same list on every rank; result on every rank).
    PointValues
    evaluate(const std::vector<Vec3> &points) const;
    /// The rows of N at points (same list on every rank; result on every rank), for a coupling
    /// that works in the finite-element space itself (a projection onto it): evaluate(points) is
    /// N u and apply_point_forces(points, f) is N^T f with these rows.
    std::vector<InterpolationRow>
    interpolation_rows(const std::vector<Vec3> &points) const;
    /// Point searches done by apply_point_forces and evaluate: the point -> (cell, reference
    /// point) map is kept and searched again only when the points change (a point that stays in
    /// its cell is re-mapped in that cell without a search).
    unsigned long
    point_searches() const;

    // --- checkpoint ---
    /// Time, y = (u, q), y' and the point loads to an HDF5 file (one rank only: throws
    /// std::runtime_error on several ranks). The solid reading it must have been set up with the
    /// same parameters, boundary conditions and contacts.
    void
    write_checkpoint(const std::string &path) const;
    /// Restores what write_checkpoint stored; the next advance starts from a consistent state
    /// with a fresh integrator (the BDF history is not stored).
    void
    read_checkpoint(const std::string &path);
    /// Where a failed solve saves the last good state: that of the last output time the
    /// observer saw, or the one before the advance or window that failed, as a checkpoint
    /// (read_checkpoint reads it). Empty (the default): not saved.
    /// The SolveFailure's message then ends with the time of that state and the path.
    void
    set_failure_state_path(const std::string &path);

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
    /// The XDMF grid of the last output_results (its HDF5 file named relative to its folder),
    /// for an XDMF file beside it that shows other grids of the same instant too.
    std::string
    last_output_xdmf_grid(unsigned int indent_level) const;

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
