// FE checkpoint: time, y = (u, q), y' and the point loads in one HDF5 file. The BDF history of
// IDA is not stored: advance_to starts every call from a consistent state with a fresh
// integrator anyway, and advance_window re-initialises its integrator after a restart, so a
// restarted run takes the same path as an uninterrupted advance_to sequence.
//
// advance_window keeps an AMG hierarchy while G_alg stays within a factor of two of the one it
// was built for (setup_jacobian): which hierarchy preconditions CG changes the iterates in their
// last bits. The checkpoint stores that G_alg, and the restart rebuilds the hierarchy from the
// same matrix, so a restarted coupled run, whose windows all start afresh, continues bit for bit.
#include "continuum/solid_state.h"

#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>

#include <cmath>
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
    return !prm.discretization.finite_strain && !has_contact() && reuse_preconditioner &&
           prm.linear_solver.solver != "direct" && preconditioner_version == stiffness_version &&
           std::isfinite(preconditioner_g);
  }

  void
  ViscoelasticSolid::Impl::rebuild_preconditioner(const double g_alg)
  {
    // The matrix of setup_jacobian's small-strain, contact-free branch at this G_alg, in the
    // same order of operations: the hierarchy is then the one the writer had.
    ++matrix_builds;
    system_matrix.copy_from(K_vol);
    system_matrix.add(g_alg, K_dev);
    if (!spring_points.empty())
      add_spring_matrix();
    system_matrix.compress(VectorOperation::add);
    if (membrane.enabled)
      system_matrix.add(1.0, K_surf);
    linear_solver.initialize(system_matrix, *null_space);
    ++stats.preconditioner_setups;
    preconditioner_g       = g_alg;
    preconditioner_version = stiffness_version;
    // The matrix itself is rebuilt for the next alpha: it holds no state.
    matrix_alpha = std::numeric_limits<double>::quiet_NaN();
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
    file.set_attribute("preconditioner_g",
                       preconditioner_reusable() ? preconditioner_g
                                                 : std::numeric_limits<double>::quiet_NaN());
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
    if (std::isfinite(g) && !prm.discretization.finite_strain && !has_contact() &&
        reuse_preconditioner && prm.linear_solver.solver != "direct")
      rebuild_preconditioner(g);
  }
} // namespace cellmech::continuum
