# Python tests of training/detector (Debian's /usr/bin/python3 with torch), from the source tree.
set(_det_py_env "PYTHONPATH=${CMAKE_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1" "OMP_NUM_THREADS=1")
foreach(_t IN ITEMS grasp datasets metric postprocess train_export_smoke)
  add_test(NAME training_detector.${_t}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(training_detector.${_t} PROPERTIES ENVIRONMENT "${_det_py_env}" TIMEOUT 600
                       LABELS "python;training")
endforeach()
