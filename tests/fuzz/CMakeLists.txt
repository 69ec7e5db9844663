# libFuzzer targets, one per untrusted-input parser. Seeds live in tests/data/<name>/.
foreach(part IN ITEMS protocol edge_fw hal)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
