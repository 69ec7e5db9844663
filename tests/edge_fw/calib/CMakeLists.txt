# edge_calib: one test executable per concept, plus the edgegrasp-calibrate tool end to end.
# Every test name starts with "calib." so that `ctest -R calib` selects this part (also under the
# cross presets): edgegrasp_add_test's twin with gtest_discover_tests' TEST_PREFIX, which
# edgegrasp_add_test does not pass on.
find_package(nlohmann_json 3 REQUIRED)  # the JSON test edits files as JSON

function(edge_calib_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock
                                        edgegrasp::warnings)
  target_compile_definitions(${name} PRIVATE
    EDGEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EDGEGRASP_TEST_DATA_DIR="${EDGEGRASP_TEST_DATA_DIR}")
  gtest_discover_tests(${name}
    TEST_PREFIX "calib."
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${EDGEGRASP_TEST_TIMEOUT})
endfunction()

edge_calib_add_test(edge_calib_intrinsics_test SOURCES intrinsics_test.cpp
                   LIBS edgegrasp::edge_calib)
edge_calib_add_test(edge_calib_calibration_test SOURCES calibration_test.cpp
                   LIBS edgegrasp::edge_calib)
edge_calib_add_test(edge_calib_grasp_pose_test SOURCES grasp_pose_test.cpp
                   LIBS edgegrasp::edge_calib)
edge_calib_add_test(edge_calib_table_fit_test SOURCES table_fit_test.cpp
                   LIBS edgegrasp::edge_calib)
edge_calib_add_test(edge_calib_json_test SOURCES calibration_json_test.cpp
                   LIBS edgegrasp::edge_calib nlohmann_json::nlohmann_json)
edge_calib_add_test(edge_calib_point_file_test SOURCES point_file_test.cpp
                   LIBS edgegrasp::edge_calib)
edge_calib_add_test(edge_calib_arm_message_test SOURCES arm_message_test.cpp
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
