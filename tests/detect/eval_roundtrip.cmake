# Runs the evaluator with the model (dumping its predictions), then on the dump; both must print
# the same accuracy lines.
execute_process(COMMAND ${EVAL} --data ${DATA} --model ${MODEL} --dump ${DUMP}
                OUTPUT_VARIABLE with_model RESULT_VARIABLE rc1)
if(NOT rc1 EQUAL 0)
  message(FATAL_ERROR "evaluator with --model failed (${rc1}):\n${with_model}")
endif()
execute_process(COMMAND ${EVAL} --data ${DATA} --predictions ${DUMP}
                OUTPUT_VARIABLE with_dump RESULT_VARIABLE rc2)
if(NOT rc2 EQUAL 0)
  message(FATAL_ERROR "evaluator with --predictions failed (${rc2}):\n${with_dump}")
endif()
message("${with_model}")
if(NOT with_model MATCHES "image-wise top-1: [0-9.]+ %.*per-object: [0-9.]+ %")
  message(FATAL_ERROR "evaluator printed no accuracy")
endif()
if(NOT with_model STREQUAL with_dump)
  message(FATAL_ERROR "model run and its dump disagree:\n${with_dump}")
endif()
