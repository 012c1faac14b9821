// Measurements on the current state: reactions, contact forces, point-load diagnostics, errors
// against exact fields, volume averages and the field output (HDF5 + XDMF).
#include "continuum/solid_state.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <filesystem>

namespace cellmech::continuum
{
  using namespace dealii;

  const ContactBoundary *
  ViscoelasticSolid::Impl::find_contact(const std::string &name) const
  {
    for (const auto &c : contacts)
      if (c->name() == name)
        return c.get();
    return nullptr;
  }

  // One tally per contact (in the order of `contacts`), summed over the ranks.
  std::vector<ContactTally>
  ViscoelasticSolid::Impl::contact_tallies() const
  {
    auto                     &m = const_cast<Impl &>(*this);
    std::vector<ContactTally> tallies(contacts.size());
    BlockVector               res(partitioning, comm);
    m.residual(t_now, y, ydot, res, false, &tallies);
    for (auto &c : tallies)
      {
        double f[3] = {c.force[0], c.force[1], c.force[2]}, g[3];
        Utilities::MPI::sum(f, comm, g);
        for (unsigned int d = 0; d < dim; ++d)
          c.force[d] = g[d];
        c.wall_force   = Utilities::MPI::sum(c.wall_force, comm);
        c.lip_force    = Utilities::MPI::sum(c.lip_force, comm);
        c.max_depth    = Utilities::MPI::max(c.max_depth, comm);
        c.max_traction = Utilities::MPI::max(c.max_traction, comm);
      }
    return tallies;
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
    const auto &m = *impl;
    for (std::size_t k = 0; k < m.contacts.size(); ++k)
      if (m.contacts[k]->name() == "indenter")
        return to_vec(m.contact_tallies()[k].force);
    return {0, 0, 0};
  }

  Vec3
  ViscoelasticSolid::pipette_rim_force() const
  {
    return pipette_contact().force;
  }

  PipetteContact
  ViscoelasticSolid::pipette_contact() const
  {
    const auto    &m = *impl;
    PipetteContact c;
    for (std::size_t k = 0; k < m.contacts.size(); ++k)
      if (m.contacts[k]->name() == "pipette")
        {
          const ContactTally t = m.contact_tallies()[k];
          c.force              = to_vec(t.force);
          c.wall_force         = t.wall_force;
          c.lip_force          = t.lip_force;
          c.max_depth          = t.max_depth;
          c.max_traction       = t.max_traction;
        }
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
    QGauss<dim>   qf(m.prm.discretization.degree + 3);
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
              const SymmetricTensor<2, dim> s =
                  m.weight(cell) * m.law.cauchy_stress(grad[q], m.branch_strains(cell, q));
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
              const SymmetricTensor<2, dim> s =
                  m.weight(cell) * m.law.cauchy_stress(grad[q], m.branch_strains(cell, q));
              e_avg += m.law.strain(grad[q]) * fv.JxW(q);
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

  std::string
  ViscoelasticSolid::last_output_xdmf_grid(const unsigned int indent_level) const
  {
    if (impl->xdmf_entries.empty())
      throw std::logic_error("continuum: last_output_xdmf_grid before any output_results");
    return impl->xdmf_entries.back().get_xdmf_content(indent_level,
                                                      dealii::ReferenceCells::Hexahedron);
  }
} // namespace cellmech::continuum
