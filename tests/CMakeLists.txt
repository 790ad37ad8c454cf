find_package(GTest REQUIRED)
include(GoogleTest)

# roughgas_add_tests(NAME LABEL LIBS... SOURCES src...): one GoogleTest executable, its tests
# labelled LABEL (ctest -L LABEL). Long checks use the label "long" and are off by default.
function(roughgas_add_tests name label)
  cmake_parse_arguments(T "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  if(label STREQUAL "long")
    # One ctest test, not discovered: scripts/quickstart.sh test does not build the long
    # executables (target roughgas_tests), and an unbuilt discovered one would leave an
    # unlabelled "_NOT_BUILT" test in the default suite.
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(${name} PROPERTIES LABELS long TIMEOUT 7200)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 120
                         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endif()
endfunction()

foreach(m serial engine stats structure format theory scene ensemble fitting analysis reports app e2e faults package python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
if(ROUGHGAS_MPI)
  add_subdirectory(mpi)
endif()

# The layer order and the "depends on" column of ARCHITECTURE.md against every #include.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME Architecture.ModulesIncludeOnlyTheModulesBelowThemAsDocumented
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py
                   ${CMAKE_SOURCE_DIR})
  set_tests_properties(Architecture.ModulesIncludeOnlyTheModulesBelowThemAsDocumented
                       PROPERTIES LABELS architecture)
endif()
