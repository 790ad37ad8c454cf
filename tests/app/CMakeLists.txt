# Module app tests: the command line.
roughgas_add_tests(roughgas_app_tests app
  LIBS roughgas_app nlohmann_json::nlohmann_json
  SOURCES test_cli.cpp)
