# Tests mirror the sources: tests/<part> for each library, tests/e2e (real processes on loopback),
# tests/hil (the VM with vcan; run by scripts, not ctest).
foreach(part IN ITEMS protocol entropy hal link edge_fw server training e2e)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    if((part STREQUAL "server" OR part STREQUAL "e2e") AND NOT EDGEGRASP_BUILD_SERVER)
      continue()
    endif()
    # The Python tests exercise host tools only; running them again per cross target adds nothing.
    if(part STREQUAL "training" AND CMAKE_CROSSCOMPILING)
      continue()
    endif()
    add_subdirectory(${part})
  endif()
endforeach()
