# app: the robot's application edgegrasp-edge (camera -> encoder -> link -> grasp -> gripper).
# The composition root of the edge: it wires hal backends, the encoder, the offload selector,
# the calibration and the link. JPEG needs libturbojpeg for the target (optional); LOCAL needs
# detect/ and OpenCV DNN (optional: host builds have both, the cross sysroots neither).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(EDGE_TURBOJPEG QUIET IMPORTED_TARGET libturbojpeg)
endif()

add_library(edgegrasp_edge_app
  src/grasp_selector.cpp
  src/frame_encoder.cpp
  src/latent_model.cpp
  src/local_detector.cpp
  src/gripper_runner.cpp
  src/edge_loop.cpp)
add_library(edgegrasp::edge_app ALIAS edgegrasp_edge_app)
target_include_directories(edgegrasp_edge_app PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgegrasp_edge_app
  PUBLIC edgegrasp::edge_fw edgegrasp::edge_offload edgegrasp::edge_calib edgegrasp::link
         edgegrasp::hal
  PRIVATE edgegrasp::warnings)
if(EDGE_TURBOJPEG_FOUND)
  target_link_libraries(edgegrasp_edge_app PRIVATE PkgConfig::EDGE_TURBOJPEG)
  target_compile_definitions(edgegrasp_edge_app PRIVATE EDGEGRASP_EDGE_APP_HAVE_JPEG=1)
else()
  target_compile_definitions(edgegrasp_edge_app PRIVATE EDGEGRASP_EDGE_APP_HAVE_JPEG=0)
  message(STATUS "edge app: no libturbojpeg for this target; the JPEG scheme is left out")
endif()

if(TARGET edgegrasp::detect_opencv)
  target_link_libraries(edgegrasp_edge_app PRIVATE edgegrasp::detect edgegrasp::detect_opencv)
  target_compile_definitions(edgegrasp_edge_app PRIVATE EDGEGRASP_EDGE_APP_HAVE_LOCAL=1)
else()
  target_compile_definitions(edgegrasp_edge_app PRIVATE EDGEGRASP_EDGE_APP_HAVE_LOCAL=0)
  message(STATUS "edge app: no detect/ or OpenCV DNN for this target; the LOCAL scheme is left out")
endif()

add_executable(edgegrasp-edge src/main.cpp)
target_link_libraries(edgegrasp-edge PRIVATE edgegrasp::edge_app edgegrasp::hal_sim
  edgegrasp::hal_canopen edgegrasp::hal_linux edgegrasp::hal_gripper_emu CLI11::CLI11
  nlohmann_json::nlohmann_json edgegrasp::warnings)
