# Module analysis tests: theory for a scene, checked against simulations; the steady-state
# verdict on simulations (sawtooth, elastic equilibrium, free cooling); the initial state, target growth, power-law fit and digit rules. The calibration over independent ensembles is labelled "long".
roughgas_add_tests(roughgas_analysis_tests analysis
  LIBS roughgas_analysis
  SOURCES ${CMAKE_SOURCE_DIR}/tests/fitting/gsl_setup.cpp test_theory_for.cpp test_verdict.cpp
          test_shape_errors.cpp test_initial_state.cpp test_target.cpp test_power_law.cpp
          test_estimates.cpp test_kurtosis_bias.cpp test_structure_lags.cpp test_free_cooling.cpp)
# One ctest test (not discovered per case) so that it can have its own timeout: at K = 30 it
# runs ~10-20 minutes on 2 cores.
add_executable(roughgas_analysis_long_tests ${CMAKE_SOURCE_DIR}/tests/fitting/gsl_setup.cpp
                                            calibration_test.cpp)
target_link_libraries(roughgas_analysis_long_tests PRIVATE roughgas_analysis GTest::gtest
                                                           GTest::gtest_main)
add_test(NAME CalibrationLong COMMAND roughgas_analysis_long_tests
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(CalibrationLong PROPERTIES LABELS long TIMEOUT 7200)
# Smooth disks heated by white noise against van Noije & Ernst's a2 (~40 s on 2 cores).
roughgas_add_tests(roughgas_analysis_sonine_long_tests long
  LIBS roughgas_analysis
  SOURCES ${CMAKE_SOURCE_DIR}/tests/fitting/gsl_setup.cpp test_sonine_long.cpp)
