roughgas_add_tests(roughgas_format_tests format
  LIBS roughgas_format
  SOURCES test_value_error.cpp)
