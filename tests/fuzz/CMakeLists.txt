# libFuzzer targets, one per untrusted-input parser. Seeds live in tests/data/<name>/.
foreach(part IN ITEMS protocol edge_fw hal)
  add_subdirectory(${part})
endforeach()
