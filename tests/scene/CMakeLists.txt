# Module scene tests: parse, override, validation, writers.
roughgas_add_tests(roughgas_scene_tests scene
  LIBS roughgas_scene
  SOURCES test_parser.cpp test_json.cpp test_keys.cpp test_configuration.cpp)
target_compile_definitions(roughgas_scene_tests PRIVATE
  ROUGHGAS_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes")

# Bounded libFuzzer run of the scene parser (ctest -L fuzz), seeded from scenes/*.toml.
# Only in a clang build configured with -DROUGHGAS_FUZZ=ON (see scene/fuzz.cmake).
if(ROUGHGAS_FUZZ AND TARGET roughgas_fuzz_scene)
  set(_corpus ${CMAKE_BINARY_DIR}/fuzz_scene_corpus)
  file(MAKE_DIRECTORY ${_corpus})
  add_test(NAME fuzz_scene_parser
    COMMAND roughgas_fuzz_scene -max_total_time=30 -runs=5000000 -timeout=5
            -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1
            -dict=${CMAKE_SOURCE_DIR}/scene/fuzz_scene.dict
            ${_corpus} ${CMAKE_SOURCE_DIR}/scenes)
  set_tests_properties(fuzz_scene_parser PROPERTIES LABELS fuzz TIMEOUT 120)
endif()
