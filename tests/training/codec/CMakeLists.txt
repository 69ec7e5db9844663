# Python tests of training/codec (Debian's /usr/bin/python3 with torch); they run from the source tree.
set(_codec_py_env "PYTHONPATH=${CMAKE_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1" "OMP_NUM_THREADS=1")
foreach(_t IN ITEMS model_file fixed_point int_reference rans golden pipeline evaluate)
  add_test(NAME training_codec.${_t}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(training_codec.${_t} PROPERTIES ENVIRONMENT "${_codec_py_env}" TIMEOUT 600
                       LABELS "python;training")
endforeach()
