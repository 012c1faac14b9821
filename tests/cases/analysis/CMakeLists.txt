# Tests of the shared analysis (one test_<module>.cc per module in cases/analysis/), globbed like the
# library so a new module and its test need no edit here.
file(GLOB analysis_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
cellmech_add_gtest(test_cases_analysis
  SOURCES ${analysis_tests}
  LIBRARIES cellmech_analysis)
