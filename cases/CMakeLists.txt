# The `cellmech` program and what every case shares: the experiment registry, scene reading, result
# files (summary.json, CSV), progress reporting and the command line itself (cli.cc).
add_library(cellmech_cases_common
  common/calibration.cc
  common/cli.cc
  common/experiment.cc
  common/json.cc
  common/plateau_criterion.cc
  common/plotting.cc
  common/progress.cc
  common/result_sink.cc
  common/run_checkpoint.cc
  common/scene.cc
  common/scene_units.cc
  common/summary.cc
  common/study.cc
  common/sweep.cc
  common/whole_cell_case.cc
)
target_include_directories(cellmech_cases_common PUBLIC
  ${PROJECT_SOURCE_DIR}
  ${PROJECT_BINARY_DIR}/generated)
# cli.cc and the rest-shape cache include the generated version header (cmake/CellMechVersion.cmake).
add_dependencies(cellmech_cases_common cellmech_version)
target_link_libraries(cellmech_cases_common
  PUBLIC cellmech_dealii Eigen3::Eigen OpenMP::OpenMP_CXX cellmech_particles
  # The continuum for `cellmech calibrate` (the Prony fit) and MPI start-up of `cellmech sweep`.
  PRIVATE cellmech_continuum cellmech_warnings)

add_executable(cellmech main.cc)
target_link_libraries(cellmech PRIVATE cellmech_cases_common cellmech_warnings)
set_target_properties(cellmech PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# cellmech_add_case(<name> SOURCES <files...> [LIBRARIES <targets...>])
#
# A case registers itself from a static object in its own sources (CELLMECH_REGISTER_EXPERIMENT).
# Nothing else refers to that object, so a static library would let the linker drop it; an OBJECT
# library linked straight into `cellmech` keeps every object file.
function(cellmech_add_case name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "cellmech_add_case(${name}): no SOURCES")
  endif()
  set(target cellmech_case_${name})
  add_library(${target} OBJECT ${ARG_SOURCES})
  target_link_libraries(${target}
    PUBLIC cellmech_particles cellmech_cases_common cellmech_analysis ${ARG_LIBRARIES}
    PRIVATE cellmech_warnings)
  target_link_libraries(cellmech PRIVATE ${target})
  # For other programs with every case in them (the scene fuzzer, tests/fuzz/).
  set_property(GLOBAL APPEND PROPERTY CELLMECH_CASE_TARGETS ${target})
endfunction()

add_subdirectory(analysis)

# The support, apex and penalty set-up both continuum cases share.
add_library(cellmech_continuum_case_setup STATIC common/continuum_setup.cc)
target_link_libraries(cellmech_continuum_case_setup
  PUBLIC cellmech_continuum cellmech_cases_common PRIVATE cellmech_warnings)

# A whole-cell case run coupled: the particle patch, the finite-element ball, the handshake.
add_library(cellmech_coupled_case STATIC common/coupled_cell.cc common/rest_shape_cache.cc)
add_dependencies(cellmech_coupled_case cellmech_version)
target_link_libraries(cellmech_coupled_case
  PUBLIC cellmech_coupling cellmech_continuum_case_setup cellmech_cases_common
  PRIVATE cellmech_warnings)

# Every case folder with a CMakeLists.txt (common/ is the library above).
file(GLOB case_folders LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT case_folders)
foreach(folder ${case_folders})
  if(NOT folder MATCHES "^(common|analysis)$" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
