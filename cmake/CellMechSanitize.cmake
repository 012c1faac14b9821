# Checked builds, each in its own build folder (docs/reliability.md):
#
# CELLMECH_SANITIZE=ON: the project's own code is compiled and linked with AddressSanitizer and
# UndefinedBehaviorSanitizer; every report is fatal (-fno-sanitize-recover), so a test with a report
# fails. deal.II, Trilinos and the other libraries are not instrumented: ASan still sees their heap
# through the intercepted malloc/free, but not their stack or globals. `make test-sanitize` builds
# build-sanitize and runs the unit label there with tests/sanitizer/*.supp.
#
# CELLMECH_DEALII_DEBUG=ON: link deal.II's Debug library (libdeal.ii.g.so, shipped by Debian's
# libdeal.ii-dev) and compile with DEBUG, so that deal.II's Assert()s are on in its library and in
# its headers (templates instantiated in our code). Every translation unit must agree on DEBUG
# (deal.II's classes carry debug-only members), so the option applies to the whole build folder.
option(CELLMECH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CELLMECH_DEALII_DEBUG "Link deal.II's Debug library, its Assert()s on" OFF)

if(CELLMECH_SANITIZE)
  set(cellmech_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=all
                              -fno-omit-frame-pointer)
  add_compile_options(${cellmech_sanitize_flags})
  add_link_options(${cellmech_sanitize_flags})
endif()
