# Runs BIN with ARGS; checks the exit code is EXPECT and that stdout+stderr match REGEX.
execute_process(COMMAND ${BIN} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT}\nargs: ${ARGS}\n--- output ---\n${all}")
endif()
if(NOT "${all}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'\nargs: ${ARGS}\n--- output ---\n${all}")
endif()
# A result (exit 0) never holds NaN, infinity or a JSON null; messages may echo a bad input.
if("${EXPECT}" STREQUAL "0" AND "${out}" MATCHES "[^a-zA-Z](nan|NaN|inf|null)[^a-zA-Z]")
  message(FATAL_ERROR "result contains NaN, inf or null\n--- output ---\n${out}")
endif()
