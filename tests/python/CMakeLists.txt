# The Python module's tests (pytest), against this build's module. Not
# under the sanitizers (an instrumented module needs its runtime preloaded
# into python): label nosan.
add_test(NAME python.pytest
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BUDVLN_BINARY=${CMAKE_BINARY_DIR}/budvln"
  LABELS "python;nosan" TIMEOUT 600)
