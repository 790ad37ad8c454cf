# End-to-end tests: they run the real build/roughgas executable.
roughgas_add_tests(roughgas_e2e_tests e2e
  LIBS nlohmann_json::nlohmann_json
  SOURCES test_ensemble_cli.cpp test_goodness_of_fit.cpp test_spheres_cli.cpp)
target_compile_definitions(roughgas_e2e_tests PRIVATE ROUGHGAS_EXE="$<TARGET_FILE:roughgas>"
                                                      ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(roughgas_e2e_tests PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(roughgas_e2e_tests roughgas)

# The hard-case suite (label "hard", also run under ASan + UBSan), the bad-input
# table (label "e2e") and the opt-in 1e9-collision bookkeeping run (label "long").
add_subdirectory(hard)
