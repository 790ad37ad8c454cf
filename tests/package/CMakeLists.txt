# The installed package: `cmake --install` into a fresh prefix, then a consumer project built
# with find_package(roughgas) and with pkg-config (label "package").
add_test(NAME package_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/package-test)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)
if(TARGET roughgas_python)  # and the Python module, installed and imported from the prefix
  set_tests_properties(package_consumer PROPERTIES ENVIRONMENT
    "ROUGHGAS_PYTHON=${ROUGHGAS_PYTHON_EXECUTABLE};ROUGHGAS_PYTHON_INSTALL_DIR=${ROUGHGAS_PYTHON_INSTALL_DIR}")
endif()

# docs/cpp.md's example built in this tree as well (no install): its <roughgas/...> includes
# resolve from a build tree, and it compiles warning-free; its output is the page's.
set(_doc ${CMAKE_SOURCE_DIR}/docs/cpp.md)
set(_block ${CMAKE_CURRENT_SOURCE_DIR}/doc_block.sh)
set(_example ${CMAKE_CURRENT_BINARY_DIR}/cpp_example.cpp)
set(_expected ${CMAKE_CURRENT_BINARY_DIR}/cpp_example.expected)
add_custom_command(OUTPUT ${_example} ${_expected}
  COMMAND ${_block} ${_doc} cpp > ${_example}
  COMMAND ${_block} ${_doc} "" "Its output" > ${_expected}
  DEPENDS ${_doc} ${_block} COMMENT "docs/cpp.md: the example and its output" VERBATIM)
add_executable(roughgas_cpp_example ${_example})
target_link_libraries(roughgas_cpp_example PRIVATE roughgas::roughgas)
add_test(NAME cpp_example_in_tree
  COMMAND sh -c "\"$1\" | diff -u \"$2\" - || { echo 'docs/cpp.md: the output differs from the page (page -, run +)'; exit 1; }"
          sh $<TARGET_FILE:roughgas_cpp_example> ${_expected})
set_tests_properties(cpp_example_in_tree PROPERTIES LABELS package TIMEOUT 300)
