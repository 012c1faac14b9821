#pragma once
// Scene parameters of the continuum (section `Continuum`), one sub-struct per subsection of the
// parameter file. Free of deal.II headers so that cases and the coupling include it cheaply.
#include "continuum/material.h"

#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::continuum
{
  using Vec3 = std::array<double, 3>;

  /// `Continuum/Geometry`.
  struct GeometryParameters
  {
    std::string                 shape = "block"; ///< block | ball
    Vec3                        block_min{0, 0, 0}, block_max{1, 1, 1};
    std::array<unsigned int, 3> subdivisions{1, 1, 1};
    Vec3                        ball_center{0, 0, 0};
    double                      ball_radius = 1.0;
    double flattening_fraction      = 0.0; ///< contact patch radius / R of a cell resting on a dish
    unsigned int global_refinements = 0;
    Vec3         refinement_center{0, 0, 0};
    double       refinement_radius = 0.0;
    unsigned int local_refinements = 0;
    /// Further regions (centre, radius) refined as the one around refinement_center: where a
    /// second tool acts (microinjection's holding pipette, opposite the coupled patch). Set by
    /// the case, not a scene entry.
    std::vector<std::pair<Vec3, double>> extra_refinements;
    /// After the local refinements, one more level for each entry, in order, of the cells
    /// within its radius of its centre: a small contact inside the refined region (the cone's
    /// tip on the whole cell of `Model = continuum`). Set by the case, not a scene entry.
    std::vector<std::pair<Vec3, double>> nested_refinements;
    /// Applied to every vertex of the finished mesh (after refinement and flattening): a body
    /// whose reference shape is not the ball's (a coupled cell in the shape its particle model
    /// relaxes to, Coupling/Rest shape). Set by the case, not a scene entry; empty: none.
    std::function<Vec3(const Vec3 &)> vertex_map;
    /// Edge of the finest cells, those around the refinement centre and, with nested
    /// refinements, inside them (contact penalties scale with it).
    double
    finest_cell_size() const;
  };

  /// `Continuum/Discretization`.
  struct DiscretizationParameters
  {
    unsigned int degree             = 1;
    bool         reduced_volumetric = false; ///< selective reduced integration (locking-free)
    unsigned int face_quadrature    = 0; ///< Gauss points per direction on loaded faces; 0: p + 1
    /// Total Lagrangian finite strain: S = G_inf (I - C^-1) + lambda ln J C^-1 (lambda = K -
    /// 2 G_inf / 3) + sum_k 2 G_k (dev E - q_k), dq_k/dt = (dev E - q_k) / tau_k, E = (C - I)/2.
    bool finite_strain = false;
  };

  /// `Continuum/Linear solver`.
  struct LinearSolverParameters
  {
    std::string  solver                    = "cg-amg"; ///< cg-amg | gmres-amg | direct
    std::string  direct_solver             = "klu";    ///< klu | mumps | cholmod (Solver = direct)
    double       tolerance                 = 1e-10;    ///< relative residual
    unsigned int max_iterations            = 2000;
    unsigned int amg_coarse_size           = 2000; ///< ML "coarse: max size" (direct solve below)
    double       amg_aggregation_threshold = 1e-4;
    unsigned int amg_smoother_sweeps       = 2; ///< Chebyshev degree
    bool         amg_w_cycle               = false;
  };

  /// `Continuum/Time integration` (IDA).
  struct TimeIntegrationParameters
  {
    double       relative_tolerance       = 1e-6;
    double       absolute_tolerance       = 1e-10; ///< on the viscous strains (dimensionless)
    double       initial_step             = 1e-4;
    double       minimum_step             = 1e-12;
    unsigned int maximum_order            = 5;
    unsigned int max_nonlinear_iterations = 10;
    /// How advance_window integrates one coupling window: "ida" (adaptive BDF, re-initialised
    /// after every load change) or "backward-euler" (one implicit Euler step per window, whose
    /// Newton matrix and factorisation serve every window of the same length).
    std::string window_scheme = "ida";
  };

  /// `Continuum/Surface membrane`: a linear surface-elastic membrane on one boundary (the
  /// cortex/membrane the particles carry where there are no particles; docs/continuum.md).
  struct SurfaceMembraneParameters
  {
    bool         enabled       = false;
    double       shear_modulus = 0.0; ///< mu_s [force/length]: the network's 2D shear modulus mu0
    double       area_modulus  = 0.0; ///< K_s [force/length]: 2D area-compression modulus
    unsigned int boundary_id   = 0;   ///< the ball's surface is 0
  };

  struct Parameters
  {
    GeometryParameters        geometry;
    DiscretizationParameters  discretization;
    Material                  material; ///< `Continuum/Material`
    LinearSolverParameters    linear_solver;
    TimeIntegrationParameters time_integration;
    SurfaceMembraneParameters surface_membrane;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Reads the `Continuum` section; throws ContinuumInputError on bad values.
    void
    parse_parameters(dealii::ParameterHandler &prm);
    void
    validate() const;
  };

  /// Declares `Contact gap` (linearized | deformed) in the current subsection: the gap
  /// convention of the cone and pipette contacts (ConeIndenter::linearized, Pipette::linearized).
  void
  declare_contact_gap_parameter(dealii::ParameterHandler &prm);
  /// Whether the `Contact gap` of the current subsection is `linearized`.
  bool
  contact_gap_is_linearized(const dealii::ParameterHandler &prm);
} // namespace cellmech::continuum
