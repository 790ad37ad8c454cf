# The fault suite. Every tests/faults/test_*.cpp joins one GoogleTest executable that
# runs the real build/roughgas (ROUGHGAS_EXE; ROUGHGAS_EXE_OVERRIDE in the environment points
# the suite at another executable, e.g. an older build). Label "faults"; each test a few seconds.
file(GLOB _fault_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(roughgas_fault_tests ${_fault_tests})
target_link_libraries(roughgas_fault_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest
                                                   GTest::gtest_main)
target_compile_definitions(roughgas_fault_tests PRIVATE ROUGHGAS_EXE="$<TARGET_FILE:roughgas>"
                                                        ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(roughgas_fault_tests PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(roughgas_fault_tests roughgas)
gtest_discover_tests(roughgas_fault_tests PROPERTIES LABELS faults TIMEOUT 120
                     DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
