#pragma once
// The small linked cell of the builder tests: radius 3, 200 membrane vertices, 120 beads and 40
// ACPs, centred in a 10^3 box; and the species table it needs.

#include "particles/builders/whole_cell.h"
#include "particles/core/species.h"

namespace cellmech::particles::test_cells
{
  inline SpeciesTable
  cell_species()
  {
    SpeciesTable s;
    s.add("membrane", 1.0);
    s.add("actin", 1.0);
    s.add("acp", 1.0);
    return s;
  }

  inline WholeCellParameters
  small_cell_parameters()
  {
    WholeCellParameters p;
    p.radius          = 3.0;
    p.vertices        = 200;
    p.network.n_beads = 120;
    p.network.n_acps  = 40;
    p.centre          = Eigen::Vector3d(5, 5, 5);
    p.link_reach      = 1.5;
    return p;
  }
} // namespace cellmech::particles::test_cells
