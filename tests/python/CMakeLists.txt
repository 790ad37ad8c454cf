# The Python module's tests (pytest), label "python": the module against the command line, and
# examples/fig3.py run headless. Registered only when the module is built (python/).
if(TARGET roughgas_python)
  add_test(NAME python_module
    COMMAND ${ROUGHGAS_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${ROUGHGAS_PYTHON_DIR};ROUGHGAS_EXE=$<TARGET_FILE:roughgas>;ROUGHGAS_SOURCE_DIR=${CMAKE_SOURCE_DIR};ROUGHGAS_TEST_TMP=${CMAKE_BINARY_DIR}/python-test;MPLBACKEND=Agg")
endif()
