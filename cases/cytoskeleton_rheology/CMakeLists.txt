# Bulk shear rheology of the cross-linked filament network (paper section 2.1.5, Figure 2).
cellmech_add_case(cytoskeleton_rheology SOURCES cytoskeleton_rheology.cc oscillatory_shear.cc)
target_compile_definitions(cellmech_case_cytoskeleton_rheology PRIVATE
  CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

cellmech_add_regression(cytoskeleton_rheology_tiny
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/tiny.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/tiny_reference.json
  ARGS --threads 1
  TIMEOUT 600)

# Bad polymerization input through the real `cellmech`: exit code 2, one line naming the parameter,
# nothing written (tests/cli/expect_input_error.sh).
set(cytoskeleton_error_work ${CMAKE_CURRENT_BINARY_DIR}/input_error)
function(cellmech_add_cytoskeleton_input_error_test name regex)
  add_test(NAME cli.input_error.cytoskeleton_rheology_${name}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/expect_input_error.sh
            $<TARGET_FILE:cellmech> ${cytoskeleton_error_work}/${name} "${regex}"
            run ${CMAKE_CURRENT_SOURCE_DIR}/tiny.prm ${ARGN})
  set_tests_properties(cli.input_error.cytoskeleton_rheology_${name} PROPERTIES
    LABELS unit TIMEOUT 60)
endfunction()
cellmech_add_cytoskeleton_input_error_test(unknown_polymerization
  "^cellmech: error: --set: Network/Polymerization: value 'brownian' does not match \\[Selection static\\|diffusive \\]$"
  --set Network/Polymerization=brownian)
cellmech_add_cytoskeleton_input_error_test(negative_polymerization_rate
  "^cellmech: error: --set: Diffusive polymerization/Binding rate k0: value '-1' does not match "
  --set "Diffusive polymerization/Binding rate k0=-1")
cellmech_add_cytoskeleton_input_error_test(polymerization_binding_distance_beyond_cutoff
  "^cellmech: error: .*/tiny\\.prm: Diffusive polymerization/Binding distance: d_on = 0\\.3 exceeds the actin-acp cutoff 0\\.25 of Pair DPD/Interactions, binding candidates would be missed$"
  --set Network/Polymerization=diffusive --set "Diffusive polymerization/Binding distance=0.3")

# The diffusive polymerization through the case: outputs consistent, step limit reported.
add_test(NAME cases.cytoskeleton_rheology_diffusive_polymerization
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_diffusive_run.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/tiny.prm ${CMAKE_CURRENT_BINARY_DIR}/diffusive_run)
set_tests_properties(cases.cytoskeleton_rheology_diffusive_polymerization PROPERTIES
  LABELS unit TIMEOUT 120)
