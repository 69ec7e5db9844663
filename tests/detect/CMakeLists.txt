# detect/: post-processing against PyTorch golden vectors, hand-made geometry, the metric,
# and the evaluator on a tiny generated scene set.
edgegrasp_add_test(detect_postprocess_test SOURCES postprocess_test.cpp LIBS edgegrasp::detect)
edgegrasp_add_test(detect_rect_metric_test SOURCES rect_metric_test.cpp LIBS edgegrasp::detect)
edgegrasp_add_test(detect_golden_test SOURCES golden_test.cpp LIBS edgegrasp::detect)
edgegrasp_add_test(detect_image_tensor_test SOURCES image_tensor_test.cpp LIBS edgegrasp::detect)

if(TARGET edgegrasp_detect_tools)
  # Imported targets are directory-scoped: the tools library's LibTorch/OpenCV link names need
  # them here too.
  find_package(Torch REQUIRED)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
  # LibTorch end to end: the exported TorchScript graphs + C++ post-processing on a golden image.
  edgegrasp_add_test(detect_torch_test SOURCES torch_detector_test.cpp LIBS edgegrasp_detect_tools)
  edgegrasp_add_test(detect_dataset_test SOURCES grasp_dataset_test.cpp LIBS edgegrasp_detect_tools)
  target_compile_definitions(detect_torch_test PRIVATE
    EDGEGRASP_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/detector")
endif()

if(TARGET edgegrasp-eval-grasps AND TARGET edgegrasp-scenes)
  set(tiny "${CMAKE_CURRENT_BINARY_DIR}/tiny_scenes")
  add_test(NAME DetectEval.GenerateTinySet
           COMMAND edgegrasp-scenes --out ${tiny} --count 4 --seed 4242 --objects 1-6)
  set_tests_properties(DetectEval.GenerateTinySet PROPERTIES FIXTURES_SETUP detect_tiny)
  # The model's accuracy through the evaluator, and the same numbers again from its own dump.
  add_test(NAME DetectEval.ModelAndDumpAgree
           COMMAND ${CMAKE_COMMAND} -DEVAL=$<TARGET_FILE:edgegrasp-eval-grasps> -DDATA=${tiny}
                   -DMODEL=${PROJECT_SOURCE_DIR}/models/detector
                   -DDUMP=${CMAKE_CURRENT_BINARY_DIR}/tiny_predictions.txt
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/eval_roundtrip.cmake)
  set_tests_properties(DetectEval.ModelAndDumpAgree PROPERTIES FIXTURES_REQUIRED detect_tiny
                       TIMEOUT 300)
  # A missing folder is a clear error, not an empty score.
  add_test(NAME DetectEval.MissingFolderFails
           COMMAND edgegrasp-eval-grasps --data ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder
                   --predictions ${CMAKE_CURRENT_BINARY_DIR}/none.txt)
  set_tests_properties(DetectEval.MissingFolderFails PROPERTIES WILL_FAIL TRUE)
endif()
