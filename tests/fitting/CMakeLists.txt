# Fitting module tests. Default suite (label "fitting") stays well under 4 minutes on one
# core; the full-size statistical studies are in a separate executable labelled "long".
roughgas_add_tests(roughgas_fitting_tests fitting
  LIBS roughgas_fitting
  SOURCES gsl_setup.cpp bootstrap_test.cpp
          gennorm_fit_test.cpp stop_test.cpp)
roughgas_add_tests(roughgas_fitting_long_tests long
  LIBS roughgas_fitting
  SOURCES gsl_setup.cpp fitting_long_test.cpp)
