# Python tests of training/ (Debian's /usr/bin/python3 with torch), run by ctest as smoke tests.

# edgegrasp_add_pytest(<name> <test file> TIMEOUT <s> [ENV <VAR=value>...]): pytest on one file,
# from the source tree, with the source root on PYTHONPATH and one OpenMP thread.
function(edgegrasp_add_pytest name file)
  cmake_parse_arguments(ARG "" "TIMEOUT" "ENV" ${ARGN})
  add_test(NAME ${name}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${file}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set(env "PYTHONPATH=${CMAKE_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1" "OMP_NUM_THREADS=1" ${ARG_ENV})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT ${ARG_TIMEOUT}
                       LABELS "python;training")
endfunction()

foreach(sub IN ITEMS codec detector render)
  add_subdirectory(${sub})
endforeach()
