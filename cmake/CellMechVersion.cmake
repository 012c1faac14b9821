# Version and git hash baked into the cellmech executable (`cellmech --version`, summary.json,
# the rest-shape cache key). The header is written at configure time and again at every build
# (target cellmech_version), so that it names the commit that was built, not the one that was
# configured; it is rewritten only when the hash changed, so an unchanged tree rebuilds nothing.
#
# Script mode: cmake -DSOURCE_DIR=... -DOUTPUT=... -DPROJECT_VERSION=... -P CellMechVersion.cmake
if(CMAKE_SCRIPT_MODE_FILE)
  execute_process(
    COMMAND git rev-parse --short=12 HEAD
    WORKING_DIRECTORY ${SOURCE_DIR}
    OUTPUT_VARIABLE CELLMECH_GIT_HASH
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(NOT CELLMECH_GIT_HASH)
    set(CELLMECH_GIT_HASH "unknown")
  endif()
  configure_file(${SOURCE_DIR}/cmake/version.h.in ${OUTPUT} @ONLY)
  return()
endif()

set(CELLMECH_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/cellmech/version.h)
set(CELLMECH_VERSION_COMMAND
  ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CELLMECH_VERSION_HEADER}
  -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_LIST_FILE})
execute_process(COMMAND ${CELLMECH_VERSION_COMMAND})
add_custom_target(cellmech_version
  COMMAND ${CELLMECH_VERSION_COMMAND}
  BYPRODUCTS ${CELLMECH_VERSION_HEADER}
  COMMENT "")
