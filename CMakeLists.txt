cmake_minimum_required(VERSION 3.18)
project(CellMech VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Executables link against deal.II, Trilinos and their dependencies: GNU ld needs about a minute for
# each test program, LLVM's lld a second or two. Used when present (scripts/install-deps installs it).
include(CheckLinkerFlag)
check_linker_flag(CXX "-fuse-ld=lld" CELLMECH_HAVE_LLD)
if(CELLMECH_HAVE_LLD)
  add_link_options("-fuse-ld=lld")
endif()

# deal.II brings ParameterHandler, TimerOutput, HDF5, Trilinos, SUNDIALS, p4est and MPI.
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

include(cmake/CellMechSanitize.cmake)
include(cmake/CellMechWarnings.cmake)
include(cmake/CellMechDealII.cmake)
include(cmake/CellMechVersion.cmake)
include(cmake/CellMechTesting.cmake)

enable_testing()

add_subdirectory(particles)
add_subdirectory(continuum)
add_subdirectory(coupling)
foreach(room cases tests)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()
