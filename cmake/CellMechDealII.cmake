# One interface target that carries deal.II (and through it HDF5, MPI, Trilinos, SUNDIALS) with its
# headers as SYSTEM includes, so that project code stays warning-free at -Wall -Wextra.
#
# deal.IIConfig.cmake only names the imported target (DEAL_II_TARGET_RELEASE = "deal.ii"); the target
# itself, with the long list of libraries deal.II links against, is defined in the targets file that
# DEAL_II_SETUP_TARGET would include. Without it the link line degenerates to "-ldeal.ii" and fails
# with "DSO missing from command line" for Trilinos.
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
endif()
add_library(cellmech_dealii INTERFACE)
target_include_directories(cellmech_dealii SYSTEM INTERFACE ${DEAL_II_INCLUDE_DIRS})
if(CELLMECH_DEALII_DEBUG)
  # The Debug library and the DEBUG macro its headers test (cmake/CellMechSanitize.cmake).
  target_link_libraries(cellmech_dealii INTERFACE ${DEAL_II_TARGET_DEBUG})
  target_compile_definitions(cellmech_dealii INTERFACE DEBUG)
else()
  target_link_libraries(cellmech_dealii INTERFACE ${DEAL_II_TARGET_RELEASE})
endif()
# BOOST_BIND_GLOBAL_PLACEHOLDERS: deal.II's parameter_handler.h includes boost/property_tree, whose
# use of the old boost/bind.hpp prints a deprecation "#pragma message" in every file otherwise.
target_compile_definitions(cellmech_dealii INTERFACE BOOST_NO_AUTO_PTR BOOST_BIND_GLOBAL_PLACEHOLDERS)
