#pragma once
// Point locations for the transfer operators (point forces N^T f, evaluation N u): the map from
// the coupling's points to (owned cell, reference point), kept between calls. Each point is owned
// by exactly one rank so that a force is applied once and a value reported once.
#include "continuum/parameters.h"

#include <deal.II/base/point.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/grid_tools_cache.h>

#include <memory>
#include <mpi.h>
#include <vector>

namespace cellmech::continuum
{
  struct LocatedPoint
  {
    dealii::Triangulation<3>::active_cell_iterator cell;
    dealii::Point<3>                               reference;
    bool                                           owned = false;
    /// The element's shape values at `reference`, filled by the first transfer that needs them
    /// (the points of a coupled run stay put for thousands of windows); empty: not yet.
    mutable std::vector<double> shape_values;
  };

  class PointMap
  {
  public:
    /// Forget everything (the mesh changed); the next locate() searches.
    void
    reset(const dealii::Triangulation<3> &tria, const dealii::Mapping<3> &mapping, MPI_Comm comm);
    /// The located points. Same points as last time: the stored map. Points that moved but stay
    /// in their cells (all of them, on every rank): re-mapped in those cells. Otherwise a search
    /// (counted), collective on all ranks. Throws std::invalid_argument for a point outside the
    /// mesh.
    const std::vector<LocatedPoint> &
    locate(const std::vector<Vec3> &points);
    unsigned long
    searches() const
    {
      return n_searches;
    }

  private:
    void
    search(const std::vector<Vec3> &points);
    bool
    remap(const std::vector<Vec3> &points);

    const dealii::Triangulation<3>              *tria    = nullptr;
    const dealii::Mapping<3>                    *mapping = nullptr;
    MPI_Comm                                     comm    = MPI_COMM_NULL;
    std::unique_ptr<dealii::GridTools::Cache<3>> cache;
    std::vector<Vec3>                            points;
    std::vector<LocatedPoint>                    located;
    bool                                         valid      = false;
    unsigned long                                n_searches = 0;
  };
} // namespace cellmech::continuum
