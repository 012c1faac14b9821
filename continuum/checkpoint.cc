// FE checkpoint: time, y = (u, q), y' and the point loads in one HDF5 file. The BDF history of
// IDA is not stored: advance_to starts every call from a consistent state with a fresh
// integrator anyway, and advance_window re-initialises its integrator after a restart, so a
// restarted run takes the same path as an uninterrupted advance_to sequence.
//
// advance_window keeps an AMG hierarchy while G_alg stays within a factor of two of the one it
// was built for (setup_jacobian): which hierarchy preconditions CG changes the iterates in their
// last bits. The checkpoint stores that G_alg and the entries of the matrix the hierarchy was
// built from (with a contact, that of the Newton iterate that built it), and the restart builds
// the hierarchy from them, so a restarted coupled run, whose windows all start afresh, continues
// bit for bit.
#include "continuum/solid_state.h"
#include "continuum/solve_failure.h"

#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace cellmech::continuum
{
  using namespace dealii;

  namespace
  {
    // Serial files: a parallel one would need the (cell, quadrature point) numbering of the
    // internal variables to be independent of the partition, which it is not.
    void
    require_one_rank(MPI_Comm comm, const char *what)
    {
      if (Utilities::MPI::n_mpi_processes(comm) != 1)
        throw std::runtime_error(std::string("continuum: ") + what +
                                 " works on one MPI rank only (the internal variables are numbered "
                                 "by partition)");
    }

    std::vector<double>
    values(const MPIVector &v)
    {
      std::vector<double> out(v.size());
      for (types::global_dof_index i = 0; i < v.size(); ++i)
        out[i] = v[i];
      return out;
    }

    void
    assign(MPIVector &v, const std::vector<double> &data, const std::string &name)
    {
      if (data.size() != v.size())
        throw std::runtime_error("continuum: checkpoint dataset " + name + " has " +
                                 std::to_string(data.size()) + " entries, the solid " +
                                 std::to_string(v.size()) + " (set up with other parameters?)");
      for (types::global_dof_index i = 0; i < v.size(); ++i)
        v[i] = data[i];
      v.compress(VectorOperation::insert);
    }
  } // namespace

  bool
  ViscoelasticSolid::Impl::preconditioner_reusable() const
  {
    return !prm.discretization.finite_strain && reuse_preconditioner &&
           prm.linear_solver.solver != "direct" && preconditioner_version == stiffness_version &&
           std::isfinite(preconditioner_g) && !preconditioner_matrix_entries.empty();
  }

  std::vector<double>
  ViscoelasticSolid::Impl::system_matrix_entries() const
  {
    std::vector<double> entries;
    entries.reserve(system_matrix.n_nonzero_elements());
    for (auto it = system_matrix.begin(); it != system_matrix.end(); ++it)
      entries.push_back(it->value());
    return entries;
  }

  void
  ViscoelasticSolid::Impl::set_system_matrix_entries(const std::vector<double> &entries,
                                                     const std::string         &source)
  {
    if (entries.size() != system_matrix.n_nonzero_elements())
      throw std::runtime_error(
          "continuum: checkpoint " + source + " holds " + std::to_string(entries.size()) +
          " matrix entries, the solid's matrix " +
          std::to_string(system_matrix.n_nonzero_elements()) + " (set up with other parameters?)");
    std::size_t k = 0;
    for (auto it = system_matrix.begin(); it != system_matrix.end(); ++it)
      it->value() = entries[k++];
    system_matrix.compress(VectorOperation::insert);
  }

  void
  ViscoelasticSolid::Impl::rebuild_preconditioner(const double               g_alg,
                                                  const std::vector<double> &entries)
  {
    // The hierarchy is built from the writer's matrix, in system_matrix as the writer's was (the
    // smoothers keep working on the matrix that is updated in place): it is then the writer's,
    // whether its matrix was contact-free or held the contact of some Newton iterate.
    ++matrix_builds;
    linear_solver.initialize(system_matrix, *null_space);
    preconditioner_g              = g_alg;
    preconditioner_version        = stiffness_version;
    preconditioner_matrix_entries = entries;
    // The matrix itself is rebuilt for the next alpha: it holds no state.
    matrix_alpha = std::numeric_limits<double>::quiet_NaN();
  }

  void
  ViscoelasticSolid::Impl::restore_factorisation(const double a)
  {
    const double g_alg = law.algorithmic_shear_modulus(a);
    build_newton_matrix(t_now, y, g_alg);
    linear_solver.initialize(system_matrix, *null_space);
    matrix_alpha           = a;
    matrix_version         = stiffness_version;
    preconditioner_g       = g_alg;
    preconditioner_version = stiffness_version;
    preconditioner_matrix_entries.clear();
  }

  void
  ViscoelasticSolid::Impl::write_checkpoint(const std::string &path) const
  {
    require_one_rank(comm, "write_checkpoint");
    HDF5::File file(path, HDF5::File::FileAccessMode::create);
    file.set_attribute("time", t_now);
    file.set_attribute("n_dofs", static_cast<unsigned int>(dof_handler.n_dofs()));
    file.set_attribute("n_internal_variables", static_cast<unsigned int>(n_q_total));
    file.write_dataset("u", values(y.block(0)));
    file.write_dataset("u_dot", values(ydot.block(0)));
    file.write_dataset("point_load", values(point_load));
    if (n_q_total > 0)
      {
        file.write_dataset("q", values(y.block(1)));
        file.write_dataset("q_dot", values(ydot.block(1)));
      }
    // The solver's counters are results of a run (coupling_fe_matrix_setups): a continued run
    // reports the uninterrupted run's.
    file.set_attribute("stat_jacobian_setups", stats.jacobian_setups);
    file.set_attribute("stat_residuals", stats.residuals);
    file.set_attribute("stat_time_steps", stats.time_steps);
    file.set_attribute("stat_preconditioner_setups", stats.preconditioner_setups);
    file.set_attribute("stat_integrator_setups", stats.integrator_setups);
    file.set_attribute("stat_integrator_reinits", stats.integrator_reinits);
    file.set_attribute("stat_equilibrations", stats.equilibrations);
    file.set_attribute("stat_linear_solves",
                       static_cast<unsigned int>(stats.linear_iterations.size()));
    if (!stats.linear_iterations.empty())
      file.write_dataset("stat_linear_iterations", stats.linear_iterations);
    // A direct factorisation that the next windows reuse (same alpha): the reader computes it
    // again rather than counting a new one.
    const bool factorised = prm.linear_solver.solver == "direct" && std::isfinite(matrix_alpha) &&
                            matrix_version == stiffness_version;
    file.set_attribute("factorised_alpha",
                       factorised ? matrix_alpha : std::numeric_limits<double>::quiet_NaN());
    const bool kept = preconditioner_reusable();
    file.set_attribute("preconditioner_g",
                       kept ? preconditioner_g : std::numeric_limits<double>::quiet_NaN());
    if (kept)
      file.write_dataset("preconditioner_matrix", preconditioner_matrix_entries);
  }

  void
  ViscoelasticSolid::Impl::read_checkpoint(const std::string &path)
  {
    require_one_rank(comm, "read_checkpoint");
    if (dof_handler.n_dofs() == 0)
      throw std::logic_error("continuum: read_checkpoint needs setup() first");
    HDF5::File file(path, HDF5::File::FileAccessMode::open);
    if (file.get_attribute<unsigned int>("n_dofs") != dof_handler.n_dofs() ||
        file.get_attribute<unsigned int>("n_internal_variables") != n_q_total)
      throw std::runtime_error("continuum: checkpoint " + path +
                               " belongs to a solid with another mesh or material");
    assign(y.block(0), file.open_dataset("u").read<std::vector<double>>(), "u");
    assign(ydot.block(0), file.open_dataset("u_dot").read<std::vector<double>>(), "u_dot");
    assign(point_load, file.open_dataset("point_load").read<std::vector<double>>(), "point_load");
    if (n_q_total > 0)
      {
        assign(y.block(1), file.open_dataset("q").read<std::vector<double>>(), "q");
        assign(ydot.block(1), file.open_dataset("q_dot").read<std::vector<double>>(), "q_dot");
      }
    t_now = file.get_attribute<double>("time");
    window.reset();
    loads_changed = true;
    // NaN: the writer had no hierarchy that a later window could keep; neither has the reader.
    const double g   = file.get_attribute<double>("preconditioner_g");
    preconditioner_g = std::numeric_limits<double>::quiet_NaN();
    matrix_alpha     = std::numeric_limits<double>::quiet_NaN();
    preconditioner_matrix_entries.clear();
    if (std::isfinite(g) && !prm.discretization.finite_strain && reuse_preconditioner &&
        prm.linear_solver.solver != "direct")
      {
        std::vector<double> entries;
        try
          {
            entries = file.open_dataset("preconditioner_matrix").read<std::vector<double>>();
          }
        catch (const std::exception &)
          {
            throw std::runtime_error("continuum: checkpoint " + path +
                                     " has no preconditioner_matrix (written by an older "
                                     "cellmech): it cannot continue bit for bit");
          }
        set_system_matrix_entries(entries, path);
        rebuild_preconditioner(g, entries);
      }
    const double factorised_alpha = file.get_attribute<double>("factorised_alpha");
    if (std::isfinite(factorised_alpha) && prm.linear_solver.solver == "direct" &&
        !prm.discretization.finite_strain && !has_contact() && reuse_preconditioner)
      restore_factorisation(factorised_alpha);
    stats.jacobian_setups       = file.get_attribute<unsigned int>("stat_jacobian_setups");
    stats.residuals             = file.get_attribute<unsigned int>("stat_residuals");
    stats.time_steps            = file.get_attribute<unsigned int>("stat_time_steps");
    stats.preconditioner_setups = file.get_attribute<unsigned int>("stat_preconditioner_setups");
    stats.integrator_setups     = file.get_attribute<unsigned int>("stat_integrator_setups");
    stats.integrator_reinits    = file.get_attribute<unsigned int>("stat_integrator_reinits");
    stats.equilibrations        = file.get_attribute<unsigned int>("stat_equilibrations");
    stats.linear_iterations.clear();
    if (file.get_attribute<unsigned int>("stat_linear_solves") > 0)
      stats.linear_iterations =
          file.open_dataset("stat_linear_iterations").read<std::vector<unsigned int>>();
  }

  void
  ViscoelasticSolid::Impl::keep_good_state()
  {
    if (failure_state_path.empty())
      return;
    last_good.kept       = true;
    last_good.t          = t_now;
    last_good.y          = y;
    last_good.ydot       = ydot;
    last_good.point_load = point_load;
  }

  std::string
  ViscoelasticSolid::Impl::save_good_state()
  {
    if (failure_state_path.empty())
      return "";
    // A solve stopped mid-iteration leaves vectors that are no state: the kept one goes back.
    if (last_good.kept)
      {
        t_now      = last_good.t;
        y          = last_good.y;
        ydot       = last_good.ydot;
        point_load = last_good.point_load;
      }
    window.reset();
    loads_changed          = true;
    const std::string when = "; last good state (t = " + SolveFailure::number(t_now) + ")";
    if (Utilities::MPI::n_mpi_processes(comm) != 1)
      return when + " not saved (a checkpoint is written on one MPI rank only)";
    // Atomic, as every checkpoint: a file under the path is a complete state.
    const std::string temporary = failure_state_path + ".tmp";
    try
      {
        write_checkpoint(temporary);
        std::filesystem::rename(temporary, failure_state_path);
      }
    catch (const std::exception &error)
      {
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        return when + " not saved: " + error.what();
      }
    return when + " saved to " + failure_state_path;
  }
} // namespace cellmech::continuum
