# Tests mirror the sources: tests/<part> for each library, tests/e2e (real processes on loopback),
# tests/attack (a clean-room client attacking the real server), tests/hil (the VM with vcan; run
# by scripts, not ctest).
# support/ first: the helpers the parts below share (edgegrasp::test_support).
add_subdirectory(support)
set(_server_parts detect server e2e attack failover wireshark)
# (tls/ is exercised through link/ and the server's session tests.)
foreach(part IN ITEMS protocol entropy int8 sim hal link detect edge_fw server training e2e attack failover
                      wireshark docs)
  if(part IN_LIST _server_parts AND NOT EDGEGRASP_BUILD_SERVER)
    continue()
  endif()
  # The Python tests exercise host tools only; running them again per cross target adds nothing.
  if((part STREQUAL "training" OR part STREQUAL "docs") AND CMAKE_CROSSCOMPILING)
    continue()
  endif()
  add_subdirectory(${part})
endforeach()
