// Scene parameters of the continuum (section `Continuum`), declared ASPECT style: default,
// pattern, "[unit] doc string".
#include "continuum/parameters.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <cmath>
#include <sstream>

namespace cellmech::continuum
{
  using namespace dealii;

  namespace
  {
    Vec3
    parse_vec3(const std::string &parameter, const std::string &text)
    {
      const auto v = Utilities::string_to_double(Utilities::split_string_list(text, ','));
      if (v.size() != 3)
        throw ContinuumInputError(parameter,
                                  "needs three comma-separated numbers, got \"" + text + "\"");
      return {v[0], v[1], v[2]};
    }

    std::vector<double>
    parse_list(const std::string &text)
    {
      if (Utilities::trim(text).empty())
        return {};
      return Utilities::string_to_double(Utilities::split_string_list(text, ','));
    }
  } // namespace

  void
  Parameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Continuum");
    {
      prm.enter_subsection("Geometry");
      prm.declare_entry(
          "Shape",
          "block",
          Patterns::Selection("block|ball"),
          "[-] block: box for verification cases and half-space approximations; ball: the cell");
      prm.declare_entry("Block min",
                        "0, 0, 0",
                        Patterns::List(Patterns::Double(), 3, 3),
                        "[length] lower corner");
      prm.declare_entry("Block max",
                        "1, 1, 1",
                        Patterns::List(Patterns::Double(), 3, 3),
                        "[length] upper corner");
      prm.declare_entry("Block subdivisions",
                        "1, 1, 1",
                        Patterns::List(Patterns::Integer(1), 3, 3),
                        "[-] coarse cells per direction (before global refinement)");
      prm.declare_entry(
          "Ball center", "0, 0, 0", Patterns::List(Patterns::Double(), 3, 3), "[length] centre");
      prm.declare_entry("Ball radius", "1", Patterns::Double(), "[length] cell radius R");
      prm.declare_entry("Flattening fraction",
                        "0",
                        Patterns::Double(0, 0.9),
                        "[-] radius of the flat contact patch on the dish over R; 0 = sphere");
      prm.declare_entry(
          "Global refinements", "0", Patterns::Integer(0, 8), "[-] uniform refinements");
      prm.declare_entry("Refinement center",
                        "0, 0, 0",
                        Patterns::List(Patterns::Double(), 3, 3),
                        "[length] point (probe or pipette tip) around which cells are refined");
      prm.declare_entry(
          "Refinement radius", "0", Patterns::Double(0), "[length] radius of the refined region");
      prm.declare_entry("Local refinements",
                        "0",
                        Patterns::Integer(0, 8),
                        "[-] refinement passes near the point");
      prm.leave_subsection();

      prm.enter_subsection("Material");
      prm.declare_entry("Long-term shear modulus", "1", Patterns::Double(), "[pressure] G_inf");
      prm.declare_entry(
          "Poisson ratio",
          "0.3",
          Patterns::Double(),
          "[-] with respect to G_inf; defines the bulk modulus unless `Bulk modulus` > 0");
      prm.declare_entry(
          "Bulk modulus", "0", Patterns::Double(), "[pressure] K; 0 = from the Poisson ratio");
      prm.declare_entry("Branch shear moduli",
                        "",
                        Patterns::Anything(),
                        "[pressure] G_k of the Maxwell branches, comma separated (empty: elastic)");
      prm.declare_entry("Branch relaxation times",
                        "",
                        Patterns::Anything(),
                        "[time] tau_k of the Maxwell branches, one per modulus");
      prm.leave_subsection();

      prm.enter_subsection("Discretization");
      prm.declare_entry(
          "Polynomial degree", "1", Patterns::Integer(1, 3), "[-] Q_p Lagrange elements");
      prm.declare_entry(
          "Volumetric integration",
          "full",
          Patterns::Selection("full|reduced"),
          "[-] reduced: selective reduced integration of the bulk term (locking-free for nu -> "
          "0.5; equivalent to a mixed u-p element with discontinuous pressure)");
      prm.declare_entry(
          "Strain",
          "small",
          Patterns::Selection("small|finite"),
          "[-] small: linear kinematics; finite: total Lagrangian, compressible neo-Hookean "
          "elastic part (G_inf, K) with the Prony branches acting on the deviatoric Green-Lagrange "
          "strain (full volumetric integration, nu <= 0.45)");
      prm.declare_entry("Face quadrature points",
                        "0",
                        Patterns::Integer(0, 12),
                        "[-] Gauss points per direction on loaded boundary faces (tractions, "
                        "suction, penalty contact); 0 = degree + 1. More points let the contact "
                        "zone grow smoothly instead of node by node");
      prm.leave_subsection();

      prm.enter_subsection("Linear solver");
      prm.declare_entry(
          "Solver",
          "cg-amg",
          Patterns::Selection("cg-amg|gmres-amg|direct"),
          "[-] CG or GMRES with ML AMG (rigid-body modes as near-null space), or a direct "
          "factorisation (Direct solver)");
      prm.declare_entry("Direct solver",
                        "klu",
                        Patterns::Selection("klu|mumps|cholmod"),
                        "[-] Factorisation of Solver = direct: klu (Amesos sparse LU without "
                        "supernodes: fine for small or two-dimensional meshes), mumps (Amesos "
                        "multifrontal with BLAS, distributed) or cholmod (supernodal Cholesky "
                        "of the symmetric matrix: the fastest solves on one rank; on several "
                        "ranks mumps is used instead)");
      prm.declare_entry(
          "Tolerance", "1e-10", Patterns::Double(0), "[-] relative residual of each linear solve");
      prm.declare_entry("Maximum iterations", "2000", Patterns::Integer(1), "[-]");
      prm.declare_entry(
          "AMG coarse size",
          "2000",
          Patterns::Integer(1),
          "[-] ML coarsens until a level has fewer unknowns, then solves it directly");
      prm.declare_entry("AMG aggregation threshold",
                        "1e-4",
                        Patterns::Double(0),
                        "[-] ML aggregation: threshold");
      prm.declare_entry(
          "AMG smoother sweeps", "2", Patterns::Integer(1), "[-] Chebyshev smoother degree");
      prm.declare_entry("AMG W cycle", "false", Patterns::Bool(), "[-] W cycle instead of V cycle");
      prm.leave_subsection();

      prm.enter_subsection("Time integration");
      prm.declare_entry(
          "Relative tolerance", "1e-6", Patterns::Double(0), "[-] IDA local error, relative");
      prm.declare_entry("Absolute tolerance",
                        "1e-10",
                        Patterns::Double(0),
                        "[-] IDA local error, absolute, on the viscous strains");
      prm.declare_entry("Initial step", "1e-4", Patterns::Double(0), "[time] first IDA step");
      prm.declare_entry(
          "Minimum step", "1e-12", Patterns::Double(0), "[time] IDA fails below this step");
      prm.declare_entry("Maximum order", "5", Patterns::Integer(1, 5), "[-] BDF order limit");
      prm.declare_entry("Maximum nonlinear iterations",
                        "10",
                        Patterns::Integer(1),
                        "[-] Newton iterations per step");
      prm.declare_entry(
          "Window scheme",
          "ida",
          Patterns::Selection("ida|backward-euler"),
          "[-] How a coupling window is integrated: ida (adaptive BDF; every window's new "
          "loads restart it, so a window costs a consistent initialisation and one or two "
          "steps of Newton solves) or backward-euler (one implicit Euler step per window: with "
          "small strain and no contact it is one linear solve with a matrix, and with Solver = "
          "direct a factorisation, that every window of the same length reuses; first order, "
          "the window should stay below 0.05 of the shortest relaxation time)");
      prm.leave_subsection();

      prm.enter_subsection("Surface membrane");
      prm.declare_entry("Enabled",
                        "false",
                        Patterns::Bool(),
                        "[-] linear surface elasticity on `Boundary id` (the membrane of the "
                        "cell where no particles carry it)");
      prm.declare_entry("Shear modulus",
                        "0",
                        Patterns::Double(0),
                        "[force/length] 2D shear modulus mu_s (mu0 of the WLC-POW network)");
      prm.declare_entry("Area modulus",
                        "0",
                        Patterns::Double(0),
                        "[force/length] 2D area-compression modulus K_s (2 mu0 + k_a + k_d of "
                        "the network)");
      prm.declare_entry("Boundary id",
                        "0",
                        Patterns::Integer(0, 255),
                        "[-] boundary carrying the membrane (ball: 0 surface, 1 flat bottom)");
      prm.leave_subsection();
    }
    prm.leave_subsection();
  }

  void
  Parameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Continuum");
    {
      prm.enter_subsection("Geometry");
      geometry.shape     = prm.get("Shape");
      geometry.block_min = parse_vec3("Block min", prm.get("Block min"));
      geometry.block_max = parse_vec3("Block max", prm.get("Block max"));
      const Vec3 s       = parse_vec3("Block subdivisions", prm.get("Block subdivisions"));
      for (unsigned int d = 0; d < 3; ++d)
        geometry.subdivisions[d] = static_cast<unsigned int>(s[d]);
      geometry.ball_center         = parse_vec3("Ball center", prm.get("Ball center"));
      geometry.ball_radius         = prm.get_double("Ball radius");
      geometry.flattening_fraction = prm.get_double("Flattening fraction");
      geometry.global_refinements  = prm.get_integer("Global refinements");
      geometry.refinement_center   = parse_vec3("Refinement center", prm.get("Refinement center"));
      geometry.refinement_radius   = prm.get_double("Refinement radius");
      geometry.local_refinements   = prm.get_integer("Local refinements");
      prm.leave_subsection();

      prm.enter_subsection("Material");
      material.long_term_shear_modulus = prm.get_double("Long-term shear modulus");
      material.poisson_ratio           = prm.get_double("Poisson ratio");
      material.bulk_modulus            = prm.get_double("Bulk modulus");
      const auto g                     = parse_list(prm.get("Branch shear moduli"));
      const auto tau                   = parse_list(prm.get("Branch relaxation times"));
      if (g.size() != tau.size())
        throw ContinuumInputError("Branch relaxation times",
                                  std::to_string(tau.size()) + " times for " +
                                      std::to_string(g.size()) + " moduli");
      material.branches.clear();
      for (std::size_t k = 0; k < g.size(); ++k)
        material.branches.push_back({g[k], tau[k]});
      prm.leave_subsection();

      prm.enter_subsection("Discretization");
      discretization.degree             = prm.get_integer("Polynomial degree");
      discretization.reduced_volumetric = prm.get("Volumetric integration") == "reduced";
      discretization.face_quadrature    = prm.get_integer("Face quadrature points");
      discretization.finite_strain      = prm.get("Strain") == "finite";
      prm.leave_subsection();

      prm.enter_subsection("Linear solver");
      linear_solver.solver                    = prm.get("Solver");
      linear_solver.direct_solver             = prm.get("Direct solver");
      linear_solver.tolerance                 = prm.get_double("Tolerance");
      linear_solver.max_iterations            = prm.get_integer("Maximum iterations");
      linear_solver.amg_coarse_size           = prm.get_integer("AMG coarse size");
      linear_solver.amg_aggregation_threshold = prm.get_double("AMG aggregation threshold");
      linear_solver.amg_smoother_sweeps       = prm.get_integer("AMG smoother sweeps");
      linear_solver.amg_w_cycle               = prm.get_bool("AMG W cycle");
      prm.leave_subsection();

      prm.enter_subsection("Time integration");
      time_integration.relative_tolerance       = prm.get_double("Relative tolerance");
      time_integration.absolute_tolerance       = prm.get_double("Absolute tolerance");
      time_integration.initial_step             = prm.get_double("Initial step");
      time_integration.minimum_step             = prm.get_double("Minimum step");
      time_integration.maximum_order            = prm.get_integer("Maximum order");
      time_integration.max_nonlinear_iterations = prm.get_integer("Maximum nonlinear iterations");
      time_integration.window_scheme            = prm.get("Window scheme");
      prm.leave_subsection();

      prm.enter_subsection("Surface membrane");
      surface_membrane.enabled       = prm.get_bool("Enabled");
      surface_membrane.shear_modulus = prm.get_double("Shear modulus");
      surface_membrane.area_modulus  = prm.get_double("Area modulus");
      surface_membrane.boundary_id   = prm.get_integer("Boundary id");
      prm.leave_subsection();
    }
    prm.leave_subsection();
    validate();
  }

  void
  Parameters::validate() const
  {
    material.validate(discretization.reduced_volumetric);
    if (geometry.shape != "block" && geometry.shape != "ball")
      throw ContinuumInputError("Shape", "must be block or ball, got \"" + geometry.shape + "\"");
    if (geometry.shape == "block")
      for (unsigned int d = 0; d < 3; ++d)
        if (!(geometry.block_max[d] > geometry.block_min[d]))
          throw ContinuumInputError("Block max", "must exceed Block min in every direction");
    if (geometry.shape == "ball" && !(geometry.ball_radius > 0))
      throw ContinuumInputError("Ball radius", "must be positive");
    if (discretization.degree < 1 || discretization.degree > 3)
      throw ContinuumInputError("Polynomial degree", "must be 1, 2 or 3");
    if (discretization.finite_strain && discretization.reduced_volumetric)
      throw ContinuumInputError(
          "Strain",
          "finite strain needs Volumetric integration = full (no locking-free "
          "finite-strain element yet)");
    if (linear_solver.solver != "cg-amg" && linear_solver.solver != "gmres-amg" &&
        linear_solver.solver != "direct")
      throw ContinuumInputError("Solver", "must be cg-amg, gmres-amg or direct");
    if (!(time_integration.relative_tolerance > 0) || !(time_integration.absolute_tolerance > 0))
      throw ContinuumInputError("Relative tolerance", "IDA tolerances must be positive");
    if (surface_membrane.enabled)
      {
        if (!(surface_membrane.shear_modulus >= 0))
          throw ContinuumInputError("Shear modulus", "the membrane's mu_s must be >= 0");
        if (!(surface_membrane.area_modulus >= 0))
          throw ContinuumInputError("Area modulus", "the membrane's K_s must be >= 0");
      }
  }
  double
  GeometryParameters::finest_cell_size() const
  {
    const double coarse =
        shape == "ball" ? ball_radius : (block_max[0] - block_min[0]) / subdivisions[0];
    return coarse / std::pow(2.0,
                             static_cast<double>(global_refinements + local_refinements +
                                                 nested_refinements.size()));
  }
  void
  declare_contact_gap_parameter(ParameterHandler &prm)
  {
    prm.declare_entry("Contact gap",
                      "linearized",
                      Patterns::Selection("linearized|deformed"),
                      "[-] linearized: small-strain contact, vertical gap at the reference "
                      "position (the theory the result is compared with); deformed: gap of the "
                      "displaced surface point to the obstacle");
  }

  bool
  contact_gap_is_linearized(const ParameterHandler &prm)
  {
    return prm.get("Contact gap") == "linearized";
  }
} // namespace cellmech::continuum
