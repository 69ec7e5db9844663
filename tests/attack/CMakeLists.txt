# The attack suite: the real edgegrasp-server (TLS 1.3, mutual auth, shipped models) under a
# clean-room Python client written from protocol/SPEC.md (edgegrasp_wire.py). Debian's python3
# with pytest; the PKI comes from scripts/make-certs.sh in a temporary folder.
if(NOT TARGET edgegrasp-server)  # tests/ adds this part only where the server is built
  message(FATAL_ERROR "tests/attack: edgegrasp-server is missing (EDGEGRASP_BUILD_SERVER is on)")
endif()
add_test(NAME attack.suite
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_attack.py)
set_tests_properties(attack.suite PROPERTIES
  ENVIRONMENT
    "EDGEGRASP_SERVER_BIN=$<TARGET_FILE:edgegrasp-server>;PYTHONDONTWRITEBYTECODE=1;EDGEGRASP_SERVER_BACKEND=$<IF:$<BOOL:${EDGEGRASP_SERVER_TORCH}>,torch,opencv>"
  # ~80 s alone; 170 s measured beside parallel builds and tests on 2 cores.
  TIMEOUT 600
  LABELS "attack;e2e")
