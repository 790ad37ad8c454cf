# Module app tests: the command line, and the runner end to end (the real executable).
roughgas_add_tests(roughgas_app_tests app
  LIBS roughgas_app nlohmann_json::nlohmann_json
  SOURCES test_cli.cpp test_cost.cpp test_output_dir.cpp test_pipeline.cpp test_progress.cpp)
target_compile_definitions(roughgas_app_tests PRIVATE ROUGHGAS_EXE="$<TARGET_FILE:roughgas>")
add_dependencies(roughgas_app_tests roughgas)
target_compile_definitions(roughgas_app_tests PRIVATE ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           ROUGHGAS_PROJECT_VERSION="${PROJECT_VERSION}")
