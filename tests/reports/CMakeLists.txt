# Reports: units (tables, LaTeX, summary.json / sweep.json round trips, reports rendered from
# the fixtures in data/), which need only the library; and end-to-end runs of the real
# executable (paper with the tiny plan, cost on a tiny scene, report rebuild). Together well
# under 4 minutes on 2 cores.
roughgas_add_tests(roughgas_reports_unit_tests reports
  LIBS roughgas_reports
  SOURCES test_tables.cpp test_summary_json.cpp test_study_reports.cpp test_kick_cycle.cpp
          test_escape.cpp)
target_compile_definitions(roughgas_reports_unit_tests PRIVATE
  ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

roughgas_add_tests(roughgas_reports_tests reports
  LIBS roughgas_reports
  SOURCES test_end_to_end.cpp)
target_compile_definitions(roughgas_reports_tests PRIVATE
  ROUGHGAS_EXE="${CMAKE_BINARY_DIR}/roughgas" ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(roughgas_reports_tests roughgas roughgas_reports_unit_tests)

# Bounded libFuzzer run of the result-folder readers (ctest -L fuzz, 60 s), seeded from
# tests/reports/data/fuzz (a 16-disk run's summary.json and replicas.bin). Only in a clang
# build configured with -DROUGHGAS_FUZZ=ON (reports/fuzz.cmake).
if(ROUGHGAS_FUZZ AND TARGET roughgas_fuzz_results)
  set(_corpus ${CMAKE_BINARY_DIR}/fuzz_results_corpus)
  file(MAKE_DIRECTORY ${_corpus})
  add_test(NAME fuzz_result_readers
    COMMAND roughgas_fuzz_results -max_total_time=60 -timeout=10 -rss_limit_mb=2048
            -max_len=65536 -print_final_stats=1 ${_corpus} ${CMAKE_SOURCE_DIR}/tests/reports/data/fuzz)
  set_tests_properties(fuzz_result_readers PROPERTIES LABELS fuzz TIMEOUT 180)
endif()
