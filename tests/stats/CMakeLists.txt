roughgas_add_tests(roughgas_stats_tests stats
  LIBS roughgas_stats
  SOURCES test_moments.cpp test_histogram.cpp test_blocking.cpp test_steady_state.cpp)
