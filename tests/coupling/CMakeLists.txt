# The handshake coupling's verification (issue 17): transfer identities, tether forces, patch
# test and thermal equilibrium; checkpoint/restart and thread invariance of a coupled run. The
# transfer tests run once more under mpirun -np 2 (the finite elements distributed, the particles
# replicated).
cellmech_add_gtest(test_coupling
  SOURCES test_coupling.cc test_coupled_restart.cc test_patch_constraints.cc ../continuum/mpi_main.cc
  LIBRARIES cellmech_coupling
  TIMEOUT 600)

if(CELLMECH_MPIEXEC)
  add_test(NAME coupling.mpi2
    COMMAND ${CELLMECH_MPIEXEC} -np 2 --oversubscribe $<TARGET_FILE:test_coupling>
            --gtest_filter=HandshakeTransfer.*:HandshakeTether.*)
  set_tests_properties(coupling.mpi2 PROPERTIES
    LABELS unit TIMEOUT 600
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()
