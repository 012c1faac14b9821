#include "continuum/transfer_operators.h"

#include "continuum/solid_state.h"

#include <deal.II/base/geometry_info.h>
#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace cellmech::continuum
{
  using namespace dealii;

  void
  PointMap::reset(const Triangulation<3> &t, const Mapping<3> &m, MPI_Comm c)
  {
    tria    = &t;
    mapping = &m;
    comm    = c;
    // One cache for all searches: its vertex-to-cell map and bounding-box tree are the costly
    // part of a search, and the mesh does not change after setup.
    cache = std::make_unique<GridTools::Cache<3>>(t, m);
    points.clear();
    located.clear();
    valid = false;
  }

  const std::vector<LocatedPoint> &
  PointMap::locate(const std::vector<Vec3> &new_points)
  {
    if (valid && new_points == points)
      return located;
    if (!(valid && remap(new_points)))
      search(new_points);
    points = new_points;
    valid  = true;
    return located;
  }

  // A point that stays inside its owned cell keeps cell and owner: only its reference point is
  // recomputed. Collective: one rank whose point left its cell makes every rank search again, so
  // that ownership stays unique.
  bool
  PointMap::remap(const std::vector<Vec3> &new_points)
  {
    int                   stays = new_points.size() == points.size() ? 1 : 0;
    std::vector<Point<3>> reference(new_points.size());
    if (stays)
      for (std::size_t p = 0; p < new_points.size() && stays; ++p)
        if (located[p].owned)
          {
            try
              {
                reference[p] =
                    mapping->transform_real_to_unit_cell(located[p].cell, to_point(new_points[p]));
                stays = GeometryInfo<3>::is_inside_unit_cell(reference[p], 1e-10) ? 1 : 0;
              }
            catch (const typename Mapping<3>::ExcTransformationFailed &)
              {
                stays = 0;
              }
          }
    if (Utilities::MPI::min(stays, comm) == 0)
      return false;
    for (std::size_t p = 0; p < new_points.size(); ++p)
      if (located[p].owned)
        {
          located[p].reference = GeometryInfo<3>::project_to_unit_cell(reference[p]);
          located[p].shape_values.clear();
        }
    return true;
  }

  // Every point is owned by exactly one rank (the lowest one whose locally owned cell holds it).
  void
  PointMap::search(const std::vector<Vec3> &pts)
  {
    ++n_searches;
    located.assign(pts.size(), LocatedPoint());
    const unsigned int        me = Utilities::MPI::this_mpi_process(comm);
    std::vector<unsigned int> owner(pts.size(), numbers::invalid_unsigned_int);
    for (std::size_t p = 0; p < pts.size(); ++p)
      {
        const Point<3> x = to_point(pts[p]);
        try
          {
            const auto found =
                GridTools::find_active_cell_around_point(*cache, x, located[p].cell, {}, 1e-10);
            if (found.first.state() != IteratorState::valid)
              continue;
            if (found.first->is_locally_owned())
              {
                located[p].cell      = found.first;
                located[p].reference = found.second;
                owner[p]             = me;
                continue;
              }
            // On a face shared with a ghost cell the search may return the ghost: try the
            // locally owned cells around the vertices of the cell it found.
            for (const unsigned int v : found.first->vertex_indices())
              for (const auto &c : cache->get_vertex_to_cell_map()[found.first->vertex_index(v)])
                if (c->is_locally_owned() && owner[p] == numbers::invalid_unsigned_int)
                  {
                    const Point<3> ref = mapping->transform_real_to_unit_cell(c, x);
                    if (GeometryInfo<3>::is_inside_unit_cell(ref, 1e-10))
                      {
                        located[p].cell      = c;
                        located[p].reference = GeometryInfo<3>::project_to_unit_cell(ref);
                        owner[p]             = me;
                      }
                  }
          }
        catch (const std::exception &)
          {
            // not in this rank's part of the mesh
          }
      }
    std::vector<unsigned int> global_owner(pts.size());
    Utilities::MPI::min(owner, comm, global_owner);
    for (std::size_t p = 0; p < pts.size(); ++p)
      {
        if (global_owner[p] == numbers::invalid_unsigned_int)
          {
            valid = false;
            throw std::invalid_argument("continuum: point (" + std::to_string(pts[p][0]) + ", " +
                                        std::to_string(pts[p][1]) + ", " +
                                        std::to_string(pts[p][2]) + ") lies outside the mesh");
          }
        located[p].owned = (global_owner[p] == me);
      }
  }

  // ---------------------------------------------------------------- solid side
  namespace
  {
    /// f(p, dofs, phi) for each point this rank owns: its cell's dof indices and the shape
    /// values at the point (what every transfer operator starts from).
    template <class F>
    void
    for_each_owned_point(const Triangulation<3>          &tria,
                         const DoFHandler<3>             &dof_handler,
                         const FiniteElement<3>          &fe,
                         const std::vector<LocatedPoint> &located,
                         F                              &&f)
    {
      const unsigned int                   n = fe.n_dofs_per_cell();
      std::vector<types::global_dof_index> dofs(n);
      for (std::size_t p = 0; p < located.size(); ++p)
        if (located[p].owned)
          {
            const DoFHandler<3>::active_cell_iterator cell(
                &tria, located[p].cell->level(), located[p].cell->index(), &dof_handler);
            cell->get_dof_indices(dofs);
            std::vector<double> &phi = located[p].shape_values;
            if (phi.size() != n)
              {
                phi.resize(n);
                for (unsigned int i = 0; i < n; ++i)
                  phi[i] = fe.shape_value(i, located[p].reference);
              }
            f(p, dofs, static_cast<const std::vector<double> &>(phi));
          }
    }
  } // namespace

  void
  ViscoelasticSolid::Impl::apply_point_forces(const std::vector<Vec3> &points,
                                              const std::vector<Vec3> &forces)
  {
    if (points.size() != forces.size())
      throw std::invalid_argument("continuum: apply_point_forces needs one force per point");
    const unsigned int n = fe.n_dofs_per_cell();
    Vector<double>     local(n);
    point_load = 0;
    for_each_owned_point(tria,
                         dof_handler,
                         fe,
                         point_map.locate(points),
                         [&](std::size_t p, const auto &dofs, const auto &phi) {
                           for (unsigned int i = 0; i < n; ++i)
                             local(i) = phi[i] * forces[p][fe.system_to_component_index(i).first];
                           hanging.distribute_local_to_global(local, dofs, point_load);
                         });
    point_load.compress(VectorOperation::add);
    loads_changed = true;
  }

  PointValues
  ViscoelasticSolid::Impl::evaluate(const std::vector<Vec3> &points) const
  {
    const unsigned int  n = fe.n_dofs_per_cell();
    std::vector<double> values(6 * points.size(), 0.0);
    ghost_a = y.block(0);
    ghost_b = ydot.block(0);
    for_each_owned_point(tria,
                         dof_handler,
                         fe,
                         point_map.locate(points),
                         [&](std::size_t p, const auto &dofs, const auto &phi) {
                           for (unsigned int i = 0; i < n; ++i)
                             {
                               const unsigned int c = fe.system_to_component_index(i).first;
                               values[6 * p + c] += phi[i] * ghost_a[dofs[i]];
                               values[6 * p + 3 + c] += phi[i] * ghost_b[dofs[i]];
                             }
                         });
    std::vector<double> total(values.size());
    Utilities::MPI::sum(values, comm, total);
    PointValues out;
    for (std::size_t p = 0; p < points.size(); ++p)
      {
        out.displacement.push_back({total[6 * p], total[6 * p + 1], total[6 * p + 2]});
        out.velocity.push_back({total[6 * p + 3], total[6 * p + 4], total[6 * p + 5]});
      }
    return out;
  }

  std::vector<InterpolationRow>
  ViscoelasticSolid::Impl::interpolation_rows(const std::vector<Vec3> &points) const
  {
    const auto                          &located = point_map.locate(points);
    const unsigned int                   n       = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    // (point, node, value) of the points this rank owns; gathered so that every rank has all.
    std::vector<std::array<double, 3>> entries;
    for (std::size_t p = 0; p < points.size(); ++p)
      if (located[p].owned)
        {
          const DoFHandler<dim>::active_cell_iterator cell(
              &tria, located[p].cell->level(), located[p].cell->index(), &dof_handler);
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < n; ++i)
            {
              if (fe.system_to_component_index(i).first != 0)
                continue;
              const double phi = fe.shape_value(i, located[p].reference);
              if (phi == 0)
                continue;
              const auto *masters = hanging.get_constraint_entries(dofs[i]);
              if (masters == nullptr)
                {
                  entries.push_back({double(p), double(dofs[i]), phi});
                  continue;
                }
              for (const auto &[master, weight] : *masters)
                entries.push_back({double(p), double(master), phi * weight});
            }
        }
    std::vector<InterpolationRow> rows(points.size());
    for (const auto &rank_entries : Utilities::MPI::all_gather(comm, entries))
      for (const auto &[p, node, value] : rank_entries)
        {
          // A node reached twice (directly and as a master of a hanging node) is one entry.
          auto      &row = rows[static_cast<std::size_t>(p)];
          const auto key = static_cast<std::uint64_t>(node);
          auto       it  = std::find(row.nodes.begin(), row.nodes.end(), key);
          if (it == row.nodes.end())
            {
              row.nodes.push_back(key);
              row.values.push_back(value);
            }
          else
            row.values[it - row.nodes.begin()] += value;
        }
    return rows;
  }

  void
  ViscoelasticSolid::Impl::add_spring_residual(MPIVector &res)
  {
    const unsigned int n = fe.n_dofs_per_cell();
    Vector<double>     local(n);
    for_each_owned_point(tria,
                         dof_handler,
                         fe,
                         spring_map.locate(spring_points),
                         [&](std::size_t p, const auto &dofs, const auto &phi) {
                           Vec3 u{0, 0, 0};
                           for (unsigned int i = 0; i < n; ++i)
                             u[fe.system_to_component_index(i).first] += phi[i] * ghost_a[dofs[i]];
                           for (unsigned int i = 0; i < n; ++i)
                             {
                               const unsigned int c = fe.system_to_component_index(i).first;
                               local(i) =
                                   spring_stiffness[p] * phi[i] * (u[c] - spring_anchors[p][c]);
                             }
                           homogeneous.distribute_local_to_global(local, dofs, res);
                         });
    res.compress(VectorOperation::add);
  }

  void
  ViscoelasticSolid::Impl::add_spring_matrix()
  {
    const unsigned int n = fe.n_dofs_per_cell();
    FullMatrix<double> km(n, n);
    for_each_owned_point(tria,
                         dof_handler,
                         fe,
                         spring_map.locate(spring_points),
                         [&](std::size_t p, const auto &dofs, const auto &phi) {
                           for (unsigned int i = 0; i < n; ++i)
                             for (unsigned int j = 0; j < n; ++j)
                               km(i, j) = fe.system_to_component_index(i).first ==
                                                  fe.system_to_component_index(j).first
                                              ? spring_stiffness[p] * phi[i] * phi[j]
                                              : 0.0;
                           homogeneous.distribute_local_to_global(km, dofs, system_matrix);
                         });
  }
} // namespace cellmech::continuum
