# Runs edgegrasp-encode on models/golden/small_48x64.rgb and compares with the golden stream.
file(REMOVE "${OUT}")
string(REPLACE "|" ";" emu_list "${EMULATOR}")
execute_process(COMMAND ${emu_list} "${TOOL}" "${GOLDEN}/random_model.egm"
                        "${GOLDEN}/small_48x64.rgb" "${OUT}" --raw 48 64
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "edgegrasp-encode failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUT}" "${GOLDEN}/small_48x64.rans"
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "edgegrasp-encode output differs from the golden bitstream")
endif()
# A bad size must be refused with exit code 2.
execute_process(COMMAND ${emu_list} "${TOOL}" "${GOLDEN}/random_model.egm"
                        "${GOLDEN}/small_48x64.rgb" "${OUT}" --raw 47 64
                RESULT_VARIABLE rc2 ERROR_VARIABLE err2)
if(NOT rc2 EQUAL 2)
  message(FATAL_ERROR "wrong-size raw image not refused (rc ${rc2}): ${err2}")
endif()
message(STATUS "${err}")
