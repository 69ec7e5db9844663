# edge_calib: pixels to millimetres. Camera intrinsics + the camera pose in the robot base frame
# + the table plane turn a grasp rectangle into a jaw opening (mm) and a grasp pose; the JSON
# calibration file; the table-extrinsic fit and its tool edgegrasp-calibrate. README.md documents
# the conventions and the file format.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

add_library(edgegrasp_edge_calib
  src/intrinsics.cpp
  src/rigid_transform.cpp
  src/table_plane.cpp
  src/calibration.cpp
  src/grasp_pose.cpp
  src/calibration_json.cpp
  src/table_fit.cpp
  src/point_file.cpp
  src/arm_message.cpp)
add_library(edgegrasp::edge_calib ALIAS edgegrasp_edge_calib)
target_include_directories(edgegrasp_edge_calib PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_edge_calib PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_edge_calib
  PUBLIC edgegrasp::edge_fw_result Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json edgegrasp::warnings)

find_package(CLI11 REQUIRED)
add_executable(edgegrasp-calibrate tools/calibrate_main.cpp)
target_link_libraries(edgegrasp-calibrate PRIVATE edgegrasp::edge_calib CLI11::CLI11
                                                  edgegrasp::warnings)
install(TARGETS edgegrasp-calibrate RUNTIME DESTINATION bin)
