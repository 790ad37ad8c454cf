# The Python module `roughgas` (pybind11): a compiled core, roughgas._core (core.cpp), and the
# pure-Python package around it (roughgas/*.py). Built by default when pybind11 and a python3
# with numpy are found; the package lands in build/python, so
#   PYTHONPATH=build/python /usr/bin/python3 -c "import roughgas"
# works after the build, and `cmake --install` puts it where that python3 finds it.
#
# Which python3: -DPython_EXECUTABLE=... when given; otherwise the first of `python3` on PATH
# and /usr/bin/python3 that imports numpy (a pyenv python3 first on PATH often lacks numpy;
# Debian's python3-numpy is for /usr/bin/python3).
if(NOT Python_EXECUTABLE)
  find_program(_roughgas_path_python python3 NO_CACHE)
  foreach(_py ${_roughgas_path_python} /usr/bin/python3)
    if(EXISTS ${_py})
      execute_process(COMMAND ${_py} -c "import numpy" RESULT_VARIABLE _rc OUTPUT_QUIET
                      ERROR_QUIET)
      if(_rc EQUAL 0)
        set(Python_EXECUTABLE ${_py})
        break()
      endif()
    endif()
  endforeach()
endif()
if(NOT Python_EXECUTABLE)
  message(STATUS "roughgas Python module: not built (no python3 with numpy; "
                 "scripts/install-deps.sh installs python3-numpy and pybind11-dev)")
  return()
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "roughgas Python module: not built (needs python3-dev and pybind11-dev; "
                 "scripts/install-deps.sh installs them)")
  return()
endif()
message(STATUS "roughgas Python module: for ${Python_EXECUTABLE} (Python ${Python_VERSION})")

set(ROUGHGAS_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
set(ROUGHGAS_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")

pybind11_add_module(roughgas_python MODULE core.cpp)
target_link_libraries(roughgas_python PRIVATE roughgas_app)
set_target_properties(roughgas_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${ROUGHGAS_PYTHON_DIR}/roughgas)

# The pure-Python part, copied next to the compiled core (re-copied when a file changes).
# py.typed: the package's annotations are its types (PEP 561).
file(GLOB _py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/roughgas/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/roughgas/py.typed)
foreach(_f ${_py_sources})
  get_filename_component(_n ${_f} NAME)
  configure_file(${_f} ${ROUGHGAS_PYTHON_DIR}/roughgas/${_n} COPYONLY)
endforeach()

# Installed where this python3 looks under the prefix: lib/python3.X/dist-packages for
# Debian's interpreter (so --prefix /usr/local needs no PYTHONPATH), site-packages otherwise.
execute_process(COMMAND ${Python_EXECUTABLE} -c
  "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
  OUTPUT_VARIABLE _py_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(ROUGHGAS_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${_py_site}
    CACHE STRING "Where `cmake --install` puts the roughgas Python package (relative to the prefix)")
install(TARGETS roughgas_python LIBRARY DESTINATION ${ROUGHGAS_PYTHON_INSTALL_DIR}/roughgas)
install(FILES ${_py_sources} DESTINATION ${ROUGHGAS_PYTHON_INSTALL_DIR}/roughgas)
