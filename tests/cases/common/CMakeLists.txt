cellmech_add_gtest(cases_common_tests
  SOURCES
    test_calibration.cc
    test_json_summary.cc
    test_plateau_criterion.cc
    test_progress.cc
    test_result_sink.cc
    test_scene.cc
    test_scene_units.cc
    test_study.cc
  LIBRARIES cellmech_cases_common cellmech_continuum
  LABELS unit)
