edgegrasp_add_test(edge_app_grasp_selector_test PREFIX app. SOURCES grasp_selector_test.cpp
                   LIBS edgegrasp::edge_app)
edgegrasp_add_test(edge_app_frame_encoder_test PREFIX app. SOURCES frame_encoder_test.cpp
                   LIBS edgegrasp::edge_app edgegrasp::test_support)
# AUTO and LOCAL on every build: the reason it is left out where the build has no OpenCV DNN.
edgegrasp_add_test(edge_app_local_option_test PREFIX app. SOURCES local_option_test.cpp
                   LIBS edgegrasp::edge_app)
edgegrasp_add_test(edge_app_gripper_runner_test PREFIX app. SOURCES gripper_runner_test.cpp
                   LIBS edgegrasp::edge_app edgegrasp::hal_canopen edgegrasp::hal_sim
                        edgegrasp::hal_gripper_emu)
# LOCAL: where this build has it (detect/ and OpenCV DNN), checked against the server's detector.
if(TARGET edgegrasp::detect AND TARGET edgegrasp::server_infer AND TARGET edgegrasp::scenes)
  edgegrasp_add_test(edge_app_local_detector_test PREFIX app. SOURCES local_detector_test.cpp
                     LIBS edgegrasp::edge_app edgegrasp::server_infer edgegrasp::detect
                          edgegrasp::scenes)
  target_compile_definitions(edge_app_local_detector_test PRIVATE
    EDGEGRASP_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/detector")
endif()
# Codec v2 on the edge: the model a path selects (.egc / the bundle magic), and allocations per
# frame (its own executable: it replaces the global operator new).
edgegrasp_add_test(edge_app_latent_model_test PREFIX app. SOURCES latent_model_test.cpp
                   LIBS edgegrasp::edge_app edgegrasp::test_support)
edgegrasp_add_test(edge_app_latent_v2_alloc_test PREFIX app. SOURCES latent_v2_alloc_test.cpp
                   LIBS edgegrasp::edge_app edgegrasp::test_support)
