#pragma once
// The rest shape of a particles-only whole cell, read from a state it relaxed to, for a coupled
// cell that starts where the particle cell comes to rest (`Coupling/Rest shape`).
//
// A relaxed particle cell is not the sphere it was built as: the network releases the stresses
// it was generated with and the membrane, linked to it, follows (on the default cell the top
// sinks by 0.65 and the cell widens by 1.3 in y). A finite-element ball whose reference is the
// built sphere holds the coupled cell in that sphere instead. This class gives the relaxed
// membrane as a surface seen from the cell centre (star-shaped about it), the network's relaxed
// positions, and how far the relaxed volume and area lie from the targets the particle cell's
// constraints keep (its sphere as built).

#include "particles/builders/whole_cell.h"
#include "particles/core/species.h"

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace cellmech::particles
{
  class RelaxedCellShape
  {
  public:
    /// Reads `path`: a state file (relaxed_state.h5, or any checkpoint) of the particles-only
    /// run of the cell `cell` (same Cell radius, centre and Cytoskeleton section; any membrane
    /// resolution): its membrane particles first, as build_whole_cell() makes them, then its
    /// network. Throws std::runtime_error with a one-line reason for a file that cannot be
    /// read or does not hold such a cell.
    RelaxedCellShape(const std::filesystem::path &path,
                     const WholeCellParameters   &cell,
                     const SpeciesTable          &species);

    /// Distance from the cell centre to the relaxed membrane along `direction` (any nonzero
    /// vector): where the ray from the centre first crosses the relaxed triangles.
    double
    surface_radius(const Eigen::Vector3d &direction) const;
    /// The point of the relaxed membrane in `direction` from the cell centre.
    Eigen::Vector3d
    surface_point(const Eigen::Vector3d &direction) const;

    /// Relaxed position and species of the k-th network particle, in the order
    /// build_whole_cell() creates them (after the membrane).
    Eigen::Vector3d
    network_position(std::size_t k) const;
    SpeciesIndex
    network_species(std::size_t k) const;
    std::size_t
    network_size() const
    {
      return network.size();
    }

    /// How far the relaxed membrane's volume and area lie from those it was built with (the
    /// targets of the particle cell's constraints): relaxed / built - 1. A nonzero area strain
    /// is a tension of the particle cell that its network balances by pushing outwards.
    double
    volume_strain() const
    {
      return relaxed_volume / built_volume - 1;
    }
    double
    area_strain() const
    {
      return relaxed_area / built_area - 1;
    }
    std::size_t
    membrane_vertices() const
    {
      return vertices.size();
    }
    const std::filesystem::path &
    file() const
    {
      return source;
    }

  private:
    std::filesystem::path                     source;
    Eigen::Vector3d                           centre;
    std::vector<Eigen::Vector3d>              vertices; ///< relaxed membrane
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<Eigen::Vector3d>              triangle_direction; ///< unit centroid directions
    double                                    cos_search = -1;    ///< triangles worth testing
    std::vector<Eigen::Vector3d>              network;
    std::vector<SpeciesIndex>                 network_species_of;
    double built_volume = 0, relaxed_volume = 0, built_area = 0, relaxed_area = 0;
  };
} // namespace cellmech::particles
