#pragma once
// What the continuum tests share for their "[measure] ..." lines: figures printed once, on rank 0,
// in a short scientific form.
#include <deal.II/base/mpi.h>

#include <iostream>
#include <sstream>
#include <string>

namespace cellmech::continuum::testing
{
  inline bool
  root()
  {
    return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  }

  inline std::string
  sci(const double x)
  {
    std::ostringstream s;
    s.precision(4);
    s << std::scientific << x;
    return s.str();
  }

  inline void
  measure(const std::string &line)
  {
    if (root())
      std::cout << "[measure] " << line << std::endl;
  }
} // namespace cellmech::continuum::testing
