roughgas_add_tests(roughgas_theory_tests theory
  LIBS roughgas_theory
  SOURCES ${CMAKE_SOURCE_DIR}/tests/fitting/gsl_setup.cpp test_mean_field.cpp test_mean_field_3d.cpp)
