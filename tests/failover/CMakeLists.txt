# Failover behind HAProxy: two real edgegrasp-server processes behind HAProxy
# (deploy/haproxy/run-fleet.sh), three edgegrasp-edge robots, kill -9 of one server mid-stream,
# then its restart. Python (Debian's pytest); skips itself when haproxy is not installed.
if(NOT (TARGET edgegrasp-server AND TARGET edgegrasp-edge))
  message(FATAL_ERROR "tests/failover: needs edgegrasp-server and edgegrasp-edge "
                      "(tests/ adds this part only where the server is built)")
endif()
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
  set(_failover_sanitized 1)
else()
  set(_failover_sanitized 0)
endif()
add_test(NAME failover.haproxy_kill9
         COMMAND /usr/bin/python3 -m pytest -q -s -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_failover.py
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(failover.haproxy_kill9 PROPERTIES
  ENVIRONMENT "EDGEGRASP_SERVER_BIN=$<TARGET_FILE:edgegrasp-server>;EDGEGRASP_EDGE_BIN=$<TARGET_FILE:edgegrasp-edge>;EDGEGRASP_SERVER_BACKEND=$<IF:$<BOOL:${EDGEGRASP_SERVER_TORCH}>,torch,opencv>;EDGEGRASP_SANITIZED=${_failover_sanitized};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300
  LABELS "failover;e2e"
  # Its assertions are about time (served again within 1 s): alone on the machine, not beside
  # other tests' servers under ctest -j.
  RUN_SERIAL TRUE)
