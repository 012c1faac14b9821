# Analysis shared by the cases (fits, rheology transforms, strain, histogram metrics). It
# reads time series and numbers only, never the engine. Sources are globbed so that each analysis
# module (a .h/.cc pair) can be added without touching this file.
file(GLOB analysis_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cellmech_analysis ${analysis_sources})
target_include_directories(cellmech_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellmech_analysis
  PUBLIC cellmech_dealii Eigen3::Eigen
  PRIVATE cellmech_warnings)
