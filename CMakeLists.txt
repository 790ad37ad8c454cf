cmake_minimum_required(VERSION 3.22)
project(roughgas VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(ROUGHGAS_WERROR "Treat warnings as errors" ON)
option(ROUGHGAS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROUGHGAS_TESTS "Build the tests" ON)
option(ROUGHGAS_BENCH "Build the benchmarks" ON)
option(ROUGHGAS_FUZZ "Build the libFuzzer scene-parser target (needs clang)" OFF)
option(ROUGHGAS_MPI "Distribute replicas over MPI ranks" OFF)
option(ROUGHGAS_PYTHON "Build the Python module (when pybind11 and numpy are found)" ON)

add_compile_options(-Wall -Wextra)
if(ROUGHGAS_WERROR)
  add_compile_options(-Werror)
endif()
# g++ 12 at -O3 reports impossible std::string/vector copies (GCC PR105329, PR105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict -Wno-stringop-overflow)
endif()
if(ROUGHGAS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(ROUGHGAS_CHECK_OVERLAPS=1)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_compile_definitions(ROUGHGAS_CHECK_OVERLAPS=1)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
if(ROUGHGAS_MPI)
  # The C API only: keep the deprecated MPI-2 C++ bindings out of mpi.h.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

# The version comes from project(VERSION); the git hash rides along as build metadata
# ("0.1.0+d7ad033"): --version, summary.json and every CSV header show roughgas::version(),
# whose definition cmake/git_version.cmake writes at every build (a hash fixed at configure
# time would go stale with the next commit built incrementally).
set(ROUGHGAS_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
set(_git_version ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
    -DOUT=${ROUGHGAS_VERSION_CPP} -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake)
execute_process(COMMAND ${_git_version})
add_custom_target(roughgas_git_version COMMAND ${_git_version} BYPRODUCTS ${ROUGHGAS_VERSION_CPP}
                  COMMENT "" VERBATIM)

include(GNUInstallDirs)

# The module libraries are linked into the executable and into the Python module (a shared
# object), so they are position-independent; without semantic interposition GCC still inlines
# and calls them directly as in a plain executable.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()

# roughgas_module(NAME DEPS...): every .cpp of the calling folder (but main.cpp and fuzz_*.cpp)
# becomes the static library roughgas_NAME, linked publicly to DEPS.
function(roughgas_module name)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  list(FILTER _sources EXCLUDE REGEX ".*/(main|fuzz_[^/]*)\\.cpp$")
  add_library(roughgas_${name} STATIC ${_sources})
  add_library(roughgas::${name} ALIAS roughgas_${name})
  set_target_properties(roughgas_${name} PROPERTIES EXPORT_NAME ${name})
  # Users include <roughgas/MODULE/HEADER.hpp>; the headers include each other as
  # "MODULE/HEADER.hpp". Both resolve installed (include/ and include/roughgas/) and in a build
  # tree (build/include/roughgas/MODULE links to the sources, and the source root).
  target_include_directories(roughgas_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roughgas> ${RANDOM123_INCLUDE_DIR})
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include/roughgas)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/include/roughgas/${name}
       SYMBOLIC)
  # The headers use C++20 (std::numbers, concepts): whoever links a module compiles as C++20.
  target_compile_features(roughgas_${name} PUBLIC cxx_std_20)
  target_link_libraries(roughgas_${name} PUBLIC ${ARGN})
  install(TARGETS roughgas_${name} EXPORT roughgasTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roughgas/${name}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()

# Modules, lowest first; data flows scene -> engine -> ensemble -> analysis -> reports -> app.
foreach(_module serial engine stats structure format theory scene ensemble fitting analysis reports app)
  add_subdirectory(${_module})
endforeach()

# The installable package: bin/roughgas, the module libraries and headers,
# lib/cmake/roughgas (roughgas::roughgas and roughgas::<module>), roughgas.pc, and the scenes
# and docs under share/roughgas.
include(cmake/install.cmake)
if(ROUGHGAS_PYTHON)
  add_subdirectory(python)  # the Python module roughgas, in build/python
endif()

if(ROUGHGAS_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROUGHGAS_BENCH)
  add_subdirectory(bench)
endif()

# Build targets for scripts/quickstart.sh, so that each step compiles only what it runs:
#   roughgas_quickstart  the command and the Python module (`quickstart.sh run`)
#   roughgas_tests       every executable the default test suite runs (ctest -LE 'long|fuzz'):
#                        the test executables but the *_long_tests ones, and those benchmarks a
#                        default test runs (none today).
add_custom_target(roughgas_quickstart)
add_dependencies(roughgas_quickstart roughgas)
if(TARGET roughgas_python)
  add_dependencies(roughgas_quickstart roughgas_python)
endif()
if(ROUGHGAS_TESTS)
  function(_roughgas_test_targets dir out)
    get_property(_t DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    get_property(_subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    foreach(_d ${_subdirs})
      _roughgas_test_targets(${_d} _sub)
      list(APPEND _t ${_sub})
    endforeach()
    set(${out} ${_t} PARENT_SCOPE)
  endfunction()
  _roughgas_test_targets(${CMAKE_SOURCE_DIR}/tests _targets)
  list(FILTER _targets EXCLUDE REGEX "_long_tests$")
  add_custom_target(roughgas_tests)
  add_dependencies(roughgas_tests roughgas_quickstart ${_targets})
endif()
