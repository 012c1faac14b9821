# Continuum-only indentation (issue 7): the finite-element viscoelastic solid with a rigid obstacle.
# The set-up both continuum cases share (cases/common/continuum_setup.cc); defined by whichever of
# the two folders CMake reads first.
if(NOT TARGET cellmech_continuum_case_setup)
  add_library(cellmech_continuum_case_setup STATIC ${PROJECT_SOURCE_DIR}/cases/common/continuum_setup.cc)
  target_link_libraries(cellmech_continuum_case_setup
    PUBLIC cellmech_continuum cellmech_cases_common PRIVATE cellmech_warnings)
endif()
cellmech_add_case(continuum_indentation SOURCES continuum_indentation.cc LIBRARIES cellmech_continuum cellmech_continuum_case_setup)
target_compile_definitions(cellmech_case_continuum_indentation PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
