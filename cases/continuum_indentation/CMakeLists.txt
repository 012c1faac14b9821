# Continuum-only indentation (issue 7): the finite-element viscoelastic solid with a rigid obstacle.
cellmech_add_case(continuum_indentation SOURCES continuum_indentation.cc LIBRARIES cellmech_continuum cellmech_continuum_case_setup)
target_compile_definitions(cellmech_case_continuum_indentation PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
