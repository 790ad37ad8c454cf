# Result files, report, figures, LaTeX, manifest.
roughgas_module(reports roughgas_analysis nlohmann_json::nlohmann_json)
# The manifest records the exact build: type and flags.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
get_directory_property(_opts DIRECTORY ${CMAKE_SOURCE_DIR} COMPILE_OPTIONS)
list(JOIN _opts " " _opts)
target_compile_definitions(roughgas_reports PRIVATE
  ROUGHGAS_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} ${_opts}"
  ROUGHGAS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz.cmake)
