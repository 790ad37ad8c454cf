roughgas_add_tests(roughgas_ensemble_tests ensemble
  LIBS roughgas_ensemble
  SOURCES
    test_moments.cpp
    test_histogram.cpp
    test_blocking.cpp
    test_steady_state.cpp)
