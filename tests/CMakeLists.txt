# Tests mirror the sources: tests/<part> for each library, tests/e2e (real processes on loopback),
# tests/attack (a clean-room client attacking the real server), tests/hil (the VM with vcan; run
# by scripts, not ctest).
set(_server_parts detect server e2e attack failover wireshark)
foreach(part IN ITEMS protocol entropy hal tls link detect edge_fw server training e2e attack failover
                      wireshark)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    if(part IN_LIST _server_parts AND NOT EDGEGRASP_BUILD_SERVER)
      continue()
    endif()
    # The Python tests exercise host tools only; running them again per cross target adds nothing.
    if(part STREQUAL "training" AND CMAKE_CROSSCOMPILING)
      continue()
    endif()
    add_subdirectory(${part})
  endif()
endforeach()
