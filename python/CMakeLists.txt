# The Python module `tactex` (docs/python.md), built into build/python/tactex/ when
# pybind11 is found: PYTHONPATH=build/python makes `import tactex` work.
#
# Debian's pybind11-dev and python3-numpy are installed for Debian's interpreter, which need
# not be the python3 first on PATH (a pyenv one, say): the module is built for
# TACTEX_PYTHON_EXECUTABLE, /usr/bin/python3 unless told otherwise, and its tests run there.
set(TACTEX_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "The interpreter the Python module is built for and tested with")
set(Python3_EXECUTABLE ${TACTEX_PYTHON_EXECUTABLE})
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "tactex: no Python module (needs pybind11-dev and the development files of "
                 "${TACTEX_PYTHON_EXECUTABLE}; scripts/install-deps.sh installs them)")
  return()
endif()
message(STATUS "tactex: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# NO_EXTRAS: no link-time optimization (the bindings are not the hot path; the library is).
pybind11_add_module(tactex_python MODULE NO_EXTRAS
  module.cc
  belief.cc
  episode.cc
  results.cc
)
set_target_properties(tactex_python PROPERTIES
  OUTPUT_NAME _tactex
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/tactex)
target_link_libraries(tactex_python PRIVATE tactex::tactex tactex_warnings)
# The static library goes into a shared object: the top-level CMakeLists.txt builds it as
# position-independent code.
# The package's pure-Python part beside the extension.
add_custom_command(TARGET tactex_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/tactex/__init__.py
          ${CMAKE_BINARY_DIR}/python/tactex/__init__.py)

if(TACTEX_BUILD_TESTS)
  # unittest (tests/python/) and the worked example (examples/), on the module's interpreter,
  # sharing the C++ tests' cache of distance fields.
  set(python_env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                 TACTEX_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache
                 TACTEX_DATA_DIR=${PROJECT_SOURCE_DIR}/data)
  add_test(NAME python_tests
    COMMAND ${CMAKE_COMMAND} -E env ${python_env}
            ${Python3_EXECUTABLE} -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/python -v)
  add_test(NAME python_example_policy
    COMMAND ${CMAKE_COMMAND} -E env ${python_env}
            ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python_policy.py --object box
            --seed 3 --expect-success)
endif()
