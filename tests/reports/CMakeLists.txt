# Reports: units (tables, LaTeX, summary.json / sweep.json round trips, reports rendered from
# the fixtures in data/), which need only the library; and end-to-end runs of the real
# executable (paper with the tiny plan, cost on a tiny scene, report rebuild). Together well
# under 4 minutes on 2 cores.
roughgas_add_tests(roughgas_reports_unit_tests reports
  LIBS roughgas_reports
  SOURCES test_tables.cpp test_summary_json.cpp test_kick_cycle.cpp)
target_compile_definitions(roughgas_reports_unit_tests PRIVATE
  ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

roughgas_add_tests(roughgas_reports_tests reports
  LIBS roughgas_reports
  SOURCES test_end_to_end.cpp)
target_compile_definitions(roughgas_reports_tests PRIVATE
  ROUGHGAS_EXE="${CMAKE_BINARY_DIR}/roughgas" ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(roughgas_reports_tests roughgas roughgas_reports_unit_tests)
