# Module analysis tests: theory for a scene, checked against simulations; errors of the shape
# observables on synthetic data.
roughgas_add_tests(roughgas_analysis_tests analysis
  LIBS roughgas_analysis
  SOURCES ${CMAKE_SOURCE_DIR}/tests/fitting/gsl_setup.cpp test_theory_for.cpp
          test_shape_errors.cpp)
