# edge_calib: one test executable per concept, plus the edgegrasp-calibrate tool end to end.
# Every test name starts with "calib." so that `ctest -R calib` selects this part.
find_package(nlohmann_json 3 REQUIRED)  # the JSON test edits files as JSON


edgegrasp_add_test(edge_calib_intrinsics_test PREFIX calib. SOURCES intrinsics_test.cpp
                   LIBS edgegrasp::edge_calib)
edgegrasp_add_test(edge_calib_calibration_test PREFIX calib. SOURCES calibration_test.cpp
                   LIBS edgegrasp::edge_calib)
edgegrasp_add_test(edge_calib_grasp_pose_test PREFIX calib. SOURCES grasp_pose_test.cpp
                   LIBS edgegrasp::edge_calib)
edgegrasp_add_test(edge_calib_table_fit_test PREFIX calib. SOURCES table_fit_test.cpp
                   LIBS edgegrasp::edge_calib)
edgegrasp_add_test(edge_calib_json_test PREFIX calib. SOURCES calibration_json_test.cpp
                   LIBS edgegrasp::edge_calib nlohmann_json::nlohmann_json)
edgegrasp_add_test(edge_calib_point_file_test PREFIX calib. SOURCES point_file_test.cpp
                   LIBS edgegrasp::edge_calib)
edgegrasp_add_test(edge_calib_arm_message_test PREFIX calib. SOURCES arm_message_test.cpp
                   LIBS edgegrasp::edge_calib)

# The tool on a synthetic point file made from a known pose (tests/data/calib/
# make_synthetic_points.py); runs under the emulator in cross builds, its argument list
# '|'-separated as for EncodeTool.
string(REPLACE ";" "|" edgegrasp_calib_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
add_test(NAME calib.CalibrateTool.SyntheticPoints_RecoversThePoseAndReportsTheResidual
         COMMAND ${CMAKE_COMMAND}
                 -DTOOL=$<TARGET_FILE:edgegrasp-calibrate>
                 -DEMULATOR=${edgegrasp_calib_emulator}
                 -DDATA=${EDGEGRASP_TEST_DATA_DIR}/calib
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/calibrate_tool_out.json
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_tool_test.cmake)
set_tests_properties(calib.CalibrateTool.SyntheticPoints_RecoversThePoseAndReportsTheResidual
                     PROPERTIES TIMEOUT 300)
