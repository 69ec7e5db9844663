edgegrasp_add_test(hal_gripper_ctl_test SOURCES gripper_ctl_test.cpp
                   LIBS edgegrasp::gripper_ctl_session edgegrasp::hal_gripper_emu edgegrasp::hal_sim)
# The command line the DBC's regeneration hint names writes the committed file byte for byte.
# Cross builds run the tool under the target's emulator (qemu-user), as ctest does for targets.
add_test(NAME hal_gripper_eds_tool_dbc
         COMMAND sh -c "f=$1; shift; \"$@\" --dbc - | cmp - \"$f\" && \"$@\" --node-id 11 --dbc - | grep -q '^BO_ 395 TPDO1: 6 Gripper$'"
                 sh ${PROJECT_SOURCE_DIR}/hal/emulator/edgegrasp-gripper.dbc
                 ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:edgegrasp-gripper-eds>)
