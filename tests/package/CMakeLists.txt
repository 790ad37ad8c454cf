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
