// The public interface of ViscoelasticSolid: loads, contacts and the coupling calls forward to
// the Impl members defined in the files named in solid_state.h.
#include "continuum/viscoelastic_solid.h"

#include "continuum/contacts/cone_indenter.h"
#include "continuum/contacts/pipette.h"
#include "continuum/solid_state.h"
#include "continuum/solve_failure.h"

#include <deal.II/numerics/vector_tools.h>

#include <stdexcept>

namespace cellmech::continuum
{
  using namespace dealii;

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
                                   VectorField               value,
                                   const bool                time_dependent)
  {
    impl->dirichlet.push_back({boundary_id, components, std::move(value), time_dependent});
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
    add_contact(std::make_shared<ConeIndenterBoundary>(indenter));
  }

  void
  ViscoelasticSolid::set_pipette(const Pipette &pipette)
  {
    const auto &g = impl->prm.geometry;
    if (g.shape == "ball" && !(pipette.inner_radius < g.ball_radius))
      throw ContinuumInputError("Pipette radius",
                                "R_p = " + std::to_string(pipette.inner_radius) +
                                    " is not smaller than the cell radius " +
                                    std::to_string(g.ball_radius) +
                                    ": the cell would be swallowed, not aspirated");
    add_contact(std::make_shared<PipetteBoundary>(pipette));
  }

  void
  ViscoelasticSolid::add_contact(std::shared_ptr<ContactBoundary> contact)
  {
    if (!contact)
      throw std::invalid_argument("continuum: add_contact needs a contact");
    auto &list = impl->contacts;
    for (auto &c : list)
      if (c->name() == contact->name())
        {
          c                   = std::move(contact);
          impl->loads_changed = true;
          return;
        }
    list.push_back(std::move(contact));
    impl->loads_changed = true;
  }

  namespace
  {
    ContactBoundary &
    named_contact(std::vector<std::shared_ptr<ContactBoundary>> &list, const std::string &name)
    {
      for (auto &c : list)
        if (c->name() == name)
          return *c;
      throw std::invalid_argument("continuum: no contact named \"" + name + "\"");
    }
  } // namespace

  void
  ViscoelasticSolid::set_contact_enabled(const std::string &name, const bool enabled)
  {
    named_contact(impl->contacts, name).enabled = enabled;
    impl->loads_changed                         = true;
  }

  void
  ViscoelasticSolid::set_contact_region(const std::string                &name,
                                        std::function<bool(const Vec3 &)> region)
  {
    named_contact(impl->contacts, name).region = std::move(region);
    impl->loads_changed                        = true;
  }

  void
  ViscoelasticSolid::set_material_weight(std::function<double(const Vec3 &)> weight,
                                         const MaterialWeighting             mode)
  {
    auto &m = *impl;
    if (mode == MaterialWeighting::nodal_force && m.prm.discretization.finite_strain)
      throw ContinuumInputError("Strain",
                                "the force-based (nodal) material weighting is built for small "
                                "strain only");
    m.weight_function = std::move(weight);
    m.weighting       = mode;
    if (m.dof_handler.n_dofs() == 0)
      return; // applied by setup()
    m.apply_material_weight();
    m.assemble_system();
    // The shared constraints' loads follow the weighting (nodal_force weighs them by node).
    if (m.volume.measure.size() > 0)
      m.build_volume_load();
    if (m.area.measure.size() > 0)
      m.build_area_load();
    m.loads_changed = true;
  }

  void
  ViscoelasticSolid::set_surface_membrane(const unsigned int                  boundary_id,
                                          const double                        shear_modulus,
                                          const double                        area_modulus,
                                          std::function<double(const Vec3 &)> weight)
  {
    if (!(shear_modulus >= 0))
      throw ContinuumInputError("Shear modulus", "the membrane's mu_s must be >= 0");
    if (!(area_modulus >= 0))
      throw ContinuumInputError("Area modulus", "the membrane's K_s must be >= 0");
    auto &m    = *impl;
    m.membrane = {true, boundary_id, shear_modulus, area_modulus, std::move(weight)};
    if (m.dof_handler.n_dofs() == 0)
      return; // assembled by setup()
    m.assemble_membrane_matrix();
    ++m.stiffness_version;
    m.loads_changed = true;
  }

  void
  ViscoelasticSolid::setup()
  {
    impl->make_grid();
    impl->setup_system();
    impl->t_now = 0;
    try
      {
        impl->equilibrate(0.0);
      }
    catch (const SolveFailure &failure)
      {
        throw SolveFailure(std::string(failure.what()) + ", in the initial equilibrium (t = 0)");
      }
  }

  void
  ViscoelasticSolid::advance_to(const double                       t,
                                const double                       output_interval,
                                const std::function<void(double)> &observer)
  {
    const double from = impl->t_now;
    impl->keep_good_state();
    try
      {
        impl->advance_to(t, output_interval, observer);
      }
    catch (const SolveFailure &failure)
      {
        throw SolveFailure(std::string(failure.what()) +
                           ", advancing from t = " + SolveFailure::number(from) + " to " +
                           SolveFailure::number(t) + impl->save_good_state());
      }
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

  void
  ViscoelasticSolid::set_point_springs(const std::vector<Vec3>   &points,
                                       const std::vector<double> &stiffness)
  {
    if (points.size() != stiffness.size())
      throw std::invalid_argument("continuum: set_point_springs needs one stiffness per point");
    for (const double k : stiffness)
      if (!(k >= 0))
        throw std::invalid_argument("continuum: a point spring's stiffness must not be negative");
    impl->spring_points    = points;
    impl->spring_stiffness = stiffness;
    impl->spring_anchors.assign(points.size(), Vec3{0, 0, 0});
    ++impl->stiffness_version;
    impl->loads_changed = true;
  }

  void
  ViscoelasticSolid::set_point_spring_anchors(const std::vector<Vec3> &anchors)
  {
    if (anchors.size() != impl->spring_points.size())
      throw std::invalid_argument("continuum: one anchor per point spring needed");
    impl->spring_anchors = anchors;
    impl->loads_changed  = true;
  }

  Vec3
  ViscoelasticSolid::point_spring_force() const
  {
    const auto u = impl->evaluate(impl->spring_points);
    Vec3       f{0, 0, 0};
    for (std::size_t p = 0; p < u.displacement.size(); ++p)
      for (int c = 0; c < 3; ++c)
        f[c] += impl->spring_stiffness[p] * (impl->spring_anchors[p][c] - u.displacement[p][c]);
    return f;
  }

  std::vector<InterpolationRow>
  ViscoelasticSolid::interpolation_rows(const std::vector<Vec3> &points) const
  {
    return impl->interpolation_rows(points);
  }

  unsigned long
  ViscoelasticSolid::point_searches() const
  {
    return impl->point_map.searches();
  }

  void
  ViscoelasticSolid::advance_window(const double dt)
  {
    const double from = impl->t_now;
    try
      {
        impl->advance_window(dt);
      }
    catch (const SolveFailure &failure)
      {
        throw SolveFailure(std::string(failure.what()) +
                           ", in the window from t = " + SolveFailure::number(from) + " to " +
                           SolveFailure::number(from + dt) + impl->save_good_state());
      }
  }

  void
  ViscoelasticSolid::write_checkpoint(const std::string &path) const
  {
    impl->write_checkpoint(path);
  }

  void
  ViscoelasticSolid::set_failure_state_path(const std::string &path)
  {
    impl->failure_state_path = path;
  }

  void
  ViscoelasticSolid::read_checkpoint(const std::string &path)
  {
    impl->read_checkpoint(path);
  }

  double
  ViscoelasticSolid::time() const
  {
    return impl->t_now;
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
    m.loads_changed = true;
  }

  double
  ViscoelasticSolid::jacobian_consistency_error(const double       alpha,
                                                const double       h,
                                                const unsigned int seed)
  {
    return impl->jacobian_consistency_error(alpha, h, seed);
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
