# Both executables run the real build/roughgas (ROUGHGAS_EXE) on scenes/hard/ and on
# scratch scenes; run_exe.hpp keeps stdout and stderr apart and bounds each run's time.
set(_e2e ${CMAKE_CURRENT_SOURCE_DIR}/..)

# Hard cases: each test is a few runs at reduced size; a per-test limit so that nothing can
# stall the suite (a hung run is also killed by run_exe's own limit).
add_executable(roughgas_hard_tests ${_e2e}/test_hard_cases.cpp)
# Bad input, row by row, and docs/bad-input.md.
add_executable(roughgas_bad_input_tests ${_e2e}/test_bad_input.cpp)

foreach(t roughgas_hard_tests roughgas_bad_input_tests)
  target_link_libraries(${t} PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE ROUGHGAS_EXE="$<TARGET_FILE:roughgas>"
                                          ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR})
  add_dependencies(${t} roughgas)
endforeach()
gtest_discover_tests(roughgas_hard_tests PROPERTIES LABELS hard TIMEOUT 600
                     DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
gtest_discover_tests(roughgas_bad_input_tests PROPERTIES LABELS e2e TIMEOUT 600
                     DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})

# 1e9 collisions at N = 1000 (bench/long_run.cpp, ~5-10 minutes): opt-in, ctest -L long.
if(ROUGHGAS_BENCH)
  add_test(NAME long_run_energy_bookkeeping COMMAND long_run 1e9 1000)
  set_tests_properties(long_run_energy_bookkeeping PROPERTIES LABELS long TIMEOUT 7200)
endif()
