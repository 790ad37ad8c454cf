# Module app tests: scene parser and command line.
roughgas_add_tests(roughgas_app_tests app
  LIBS roughgas_app nlohmann_json::nlohmann_json
  SOURCES test_scene_parser.cpp test_cli.cpp)
target_compile_definitions(roughgas_app_tests PRIVATE
  ROUGHGAS_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes")
# If roughgas_app cannot link while other modules are in progress, build the app sources
# directly instead: LIBS tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
# and SOURCES ... ${CMAKE_SOURCE_DIR}/app/scene_parser.cpp ${CMAKE_SOURCE_DIR}/app/cli.cpp.

# Bounded libFuzzer run of the scene parser (ctest -L fuzz), seeded from scenes/*.toml.
# Only in a clang build configured with -DROUGHGAS_FUZZ=ON (see app/fuzz.cmake).
if(ROUGHGAS_FUZZ AND TARGET roughgas_fuzz_scene)
  set(_corpus ${CMAKE_BINARY_DIR}/fuzz_scene_corpus)
  file(MAKE_DIRECTORY ${_corpus})
  add_test(NAME fuzz_scene_parser
    COMMAND roughgas_fuzz_scene -max_total_time=30 -runs=5000000 -timeout=5
            -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1
            -dict=${CMAKE_SOURCE_DIR}/app/fuzz_scene.dict
            ${_corpus} ${CMAKE_SOURCE_DIR}/scenes)
  set_tests_properties(fuzz_scene_parser PROPERTIES LABELS fuzz TIMEOUT 120)
endif()
