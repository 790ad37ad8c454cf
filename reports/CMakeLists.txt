# Module reports: every .cpp in this folder except main.cpp goes into roughgas_reports.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _sources EXCLUDE REGEX ".*/main\\.cpp$")
if(_sources)
  add_library(roughgas_reports STATIC ${_sources})
  set(_kind PUBLIC)
else()
  add_library(roughgas_reports INTERFACE)
  set(_kind INTERFACE)
endif()
target_include_directories(roughgas_reports ${_kind} ${CMAKE_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(roughgas_reports ${_kind} roughgas_fitting nlohmann_json::nlohmann_json)
target_compile_definitions(roughgas_reports ${_kind} ROUGHGAS_VERSION="${ROUGHGAS_GIT_DESCRIBE}")
# The manifest records the exact build: type and flags.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
get_directory_property(_opts DIRECTORY ${CMAKE_SOURCE_DIR} COMPILE_OPTIONS)
list(JOIN _opts " " _opts)
target_compile_definitions(roughgas_reports PRIVATE
  ROUGHGAS_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} ${_opts}"
  ROUGHGAS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
