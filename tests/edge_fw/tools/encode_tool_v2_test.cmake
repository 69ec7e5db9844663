# Runs edgegrasp-encode with the codec v2 bundle on each golden image of tests/data/codec_v2
# (bare RGB, its size from the name) and compares with <name>.frame.bin; a copy of the bundle
# under another name is still a bundle (its magic); an encoder file named .egc is refused.
string(REPLACE "|" ";" emu_list "${EMULATOR}")
foreach(v "a_64x64;64;64" "b_96x128;96;128" "c_40x56;40;56")
  list(GET v 0 name)
  list(GET v 1 h)
  list(GET v 2 w)
  foreach(args "--raw;${h};${w}" "--raw;${h};${w};--threads;2")
    file(REMOVE "${OUT}")
    execute_process(COMMAND ${emu_list} "${TOOL}" "${DATA}/bundle.egc" "${DATA}/${name}.rgb"
                            "${OUT}" ${args}
                    RESULT_VARIABLE rc ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "edgegrasp-encode bundle.egc ${name} ${args} failed (${rc}): ${err}")
    endif()
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUT}" "${DATA}/${name}.frame.bin"
                    RESULT_VARIABLE same)
    if(NOT same EQUAL 0)
      message(FATAL_ERROR "edgegrasp-encode ${name} ${args}: output differs from ${name}.frame.bin")
    endif()
  endforeach()
endforeach()
get_filename_component(dir "${OUT}" DIRECTORY)
file(COPY_FILE "${DATA}/bundle.egc" "${dir}/bundle_copy.model")
file(REMOVE "${OUT}")
execute_process(COMMAND ${emu_list} "${TOOL}" "${dir}/bundle_copy.model" "${DATA}/a_64x64.rgb"
                        "${OUT}" --raw 64 64
                RESULT_VARIABLE rc2 ERROR_VARIABLE err2)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUT}" "${DATA}/a_64x64.frame.bin"
                RESULT_VARIABLE same2)
if(NOT rc2 EQUAL 0 OR NOT same2 EQUAL 0)
  message(FATAL_ERROR "a bundle not named .egc was not encoded as v2 (rc ${rc2}): ${err2}")
endif()
file(COPY_FILE "${GOLDEN}/random_model.egm" "${dir}/encoder_as.egc")
execute_process(COMMAND ${emu_list} "${TOOL}" "${dir}/encoder_as.egc" "${DATA}/a_64x64.rgb"
                        "${OUT}" --raw 64 64
                RESULT_VARIABLE rc3 ERROR_VARIABLE err3)
if(NOT rc3 EQUAL 2 OR NOT err3 MATCHES "bundle header: magic")
  message(FATAL_ERROR "an encoder file named .egc not refused as a bundle (rc ${rc3}): ${err3}")
endif()
message(STATUS "${err}")
