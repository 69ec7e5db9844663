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

# The grasp accuracy tool runs the real C++ evaluator and scene generator.
if(TARGET edgegrasp-eval-grasps AND TARGET edgegrasp-scenes)
  add_test(NAME training_codec.grasp_accuracy
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_grasp_accuracy.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(training_codec.grasp_accuracy PROPERTIES
    ENVIRONMENT "${_codec_py_env};EDGEGRASP_EVAL_GRASPS=$<TARGET_FILE:edgegrasp-eval-grasps>;EDGEGRASP_SCENES=$<TARGET_FILE:edgegrasp-scenes>"
    TIMEOUT 600 LABELS "python;training")
endif()
