# Python tests of training/codec (Debian's /usr/bin/python3 with torch); they run from the source tree.
foreach(_t IN ITEMS model_file fixed_point int_reference rans rans_indexed golden golden_v2 pipeline evaluate
                 hyperprior bundle pipeline_v2 export_v2)
  edgegrasp_add_pytest(training_codec.${_t} ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py TIMEOUT 600)
endforeach()

# The grasp accuracy tool runs the real C++ evaluator and scene generator.
if(TARGET edgegrasp-eval-grasps AND TARGET edgegrasp-scenes)
  edgegrasp_add_pytest(training_codec.grasp_accuracy
    ${CMAKE_CURRENT_SOURCE_DIR}/test_grasp_accuracy.py TIMEOUT 600
    ENV "EDGEGRASP_EVAL_GRASPS=$<TARGET_FILE:edgegrasp-eval-grasps>"
        "EDGEGRASP_SCENES=$<TARGET_FILE:edgegrasp-scenes>")
endif()
