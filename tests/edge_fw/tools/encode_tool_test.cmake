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
# With --threads 3 (before or after --raw): the same bytes.
foreach(args "--threads;3;--raw;48;64" "--raw;48;64;--threads;3")
  file(REMOVE "${OUT}")
  execute_process(COMMAND ${emu_list} "${TOOL}" "${GOLDEN}/random_model.egm"
                          "${GOLDEN}/small_48x64.rgb" "${OUT}" ${args}
                  RESULT_VARIABLE rc3 ERROR_VARIABLE err3)
  if(NOT rc3 EQUAL 0)
    message(FATAL_ERROR "edgegrasp-encode ${args} failed (${rc3}): ${err3}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUT}" "${GOLDEN}/small_48x64.rans"
                  RESULT_VARIABLE same3)
  if(NOT same3 EQUAL 0)
    message(FATAL_ERROR "edgegrasp-encode ${args}: output differs from the golden bitstream")
  endif()
endforeach()
# A thread count outside 1..64 or not a number is a usage error (exit 1).
foreach(bad 0 65 2x)
  execute_process(COMMAND ${emu_list} "${TOOL}" "${GOLDEN}/random_model.egm"
                          "${GOLDEN}/small_48x64.rgb" "${OUT}" --raw 48 64 --threads ${bad}
                  RESULT_VARIABLE rc4 ERROR_VARIABLE err4)
  if(NOT rc4 EQUAL 1)
    message(FATAL_ERROR "--threads ${bad} not refused as a usage error (rc ${rc4}): ${err4}")
  endif()
endforeach()
# A bad size must be refused with exit code 2.
execute_process(COMMAND ${emu_list} "${TOOL}" "${GOLDEN}/random_model.egm"
                        "${GOLDEN}/small_48x64.rgb" "${OUT}" --raw 47 64
                RESULT_VARIABLE rc2 ERROR_VARIABLE err2)
if(NOT rc2 EQUAL 2)
  message(FATAL_ERROR "wrong-size raw image not refused (rc ${rc2}): ${err2}")
endif()
message(STATUS "${err}")
