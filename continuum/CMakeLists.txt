# The finite-element viscoelastic cytoplasm (issue 7): generalized Maxwell solid on a
# parallel::distributed::Triangulation, IDA time integration, Trilinos AMG. One translation unit
# per concern (see docs/architecture.md, section Continuum): a change to the contacts, the
# transfer operators or the time integration recompiles that file alone, and the files compile in
# parallel. The price is that every file parses the deal.II headers of solid_state.h.
add_library(cellmech_continuum
  assembly.cc
  checkpoint.cc
  constitutive_law.cc
  contacts/cone_indenter.cc
  contacts/contact_boundary.cc
  contacts/pipette.cc
  contacts/placed_contact.cc
  linear_solver.cc
  linear_window.cc
  material.cc
  mpi_environment.cc
  parameters.cc
  postprocessing.cc
  system_setup.cc
  time_integration.cc
  transfer_operators.cc
  viscoelastic_solid.cc
  shared_constraints.cc
)
target_include_directories(cellmech_continuum PUBLIC ${PROJECT_SOURCE_DIR})
# CHOLMOD (SuiteSparse, a dependency of libdeal.ii-dev): the supernodal Cholesky behind
# `Direct solver = cholmod`.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_link_libraries(cellmech_continuum
  PUBLIC cellmech_dealii Eigen3::Eigen
  PRIVATE cellmech_warnings ${CHOLMOD_LIBRARY})
target_include_directories(cellmech_continuum SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})

# A clean build compiles the files as one unity translation unit: the deal.II headers are parsed
# once (56 s of CPU against 198 s split, measured under load). Developers who edit one concern at a
# time turn it off (-DCELLMECH_CONTINUUM_UNITY_BUILD=OFF) and recompile only the file they changed.
option(CELLMECH_CONTINUUM_UNITY_BUILD "Compile the continuum library as one unity translation unit" ON)
if(CELLMECH_CONTINUUM_UNITY_BUILD)
  set_target_properties(cellmech_continuum PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
endif()
