# Test helpers. Every test carries a label: `unit` and `regression` run in `make test`; `bench` does not.
find_package(GTest REQUIRED)
include(GoogleTest)

# The checked builds (CELLMECH_SANITIZE, CELLMECH_DEALII_DEBUG) run the same tests several times
# slower (AddressSanitizer at -O1: 5-30x on the continuum tests), so their tests' time limits are
# scaled by this factor. A ctest --timeout would not do it: it only sets tests without a limit.
if(CELLMECH_SANITIZE OR CELLMECH_DEALII_DEBUG)
  set(cellmech_timeout_factor 5)
else()
  set(cellmech_timeout_factor 1)
endif()

# The tests a directory defines with add_test carry their limits in set_tests_properties; they
# are scaled once, when the directory has been read (deferred from the first helper called in it,
# or from cellmech_scale_test_timeouts() in a directory that uses no helper).
function(cellmech_scale_directory_timeouts)
  get_directory_property(tests TESTS)
  foreach(test IN LISTS tests)
    get_test_property(${test} TIMEOUT limit)
    if(limit)
      math(EXPR limit "${limit} * ${cellmech_timeout_factor}")
      set_tests_properties(${test} PROPERTIES TIMEOUT ${limit})
    endif()
  endforeach()
endfunction()

macro(cellmech_scale_test_timeouts)
  get_directory_property(cellmech_scaling_deferred CELLMECH_TIMEOUTS_SCALED)
  if(cellmech_timeout_factor GREATER 1 AND NOT cellmech_scaling_deferred)
    set_directory_properties(PROPERTIES CELLMECH_TIMEOUTS_SCALED TRUE)
    cmake_language(DEFER CALL cellmech_scale_directory_timeouts)
  endif()
endmacro()

# cellmech_add_gtest(<name> SOURCES <files...> LIBRARIES <targets...> [LABELS <labels...>] [TIMEOUT s])
function(cellmech_add_gtest name)
  cellmech_scale_test_timeouts()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${cellmech_timeout_factor}")
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest GTest::gtest_main cellmech_warnings)
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()

# cellmech_add_regression(<name> SCENE <scene> REFERENCE <reference.json>
#                         [EXECUTABLE <target>] [ARGS <extra cellmech run arguments...>] [TIMEOUT s])
#
# A regression test: run `<executable> run <scene> --output <build>/regression/<name> --quiet
# <ARGS...>`, then compare the "results" of the summary.json it wrote against the reference with
# the per-key tolerances stored in the reference (tests/regression/compare_summary.py). The
# executable defaults to `cellmech`. With CELLMECH_REGENERATE=1 in the environment the test
# rewrites the reference from this run instead (see tests/README.md).
function(cellmech_add_regression name)
  cellmech_scale_test_timeouts()
  cmake_parse_arguments(ARG "" "SCENE;REFERENCE;EXECUTABLE;TIMEOUT" "ARGS" ${ARGN})
  if(NOT ARG_SCENE OR NOT ARG_REFERENCE)
    message(FATAL_ERROR "cellmech_add_regression(${name}): SCENE and REFERENCE are required")
  endif()
  if(NOT ARG_EXECUTABLE)
    set(ARG_EXECUTABLE cellmech)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 900)
  endif()
  get_filename_component(scene ${ARG_SCENE} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  get_filename_component(reference ${ARG_REFERENCE} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME regression.${name}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/regression/run_regression.sh
            $<TARGET_FILE:${ARG_EXECUTABLE}> ${scene} ${reference}
            ${CMAKE_BINARY_DIR}/regression/${name} ${ARG_ARGS})
  set_tests_properties(regression.${name} PROPERTIES LABELS regression TIMEOUT ${ARG_TIMEOUT})
endfunction()
