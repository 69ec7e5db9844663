# Google Benchmark micro-benchmarks; each prints a ratio against a named baseline from the same run.
find_package(benchmark REQUIRED)
foreach(part IN ITEMS protocol edge_fw server)
  if(part STREQUAL "server" AND NOT EDGEGRASP_BUILD_SERVER)
    continue()
  endif()
  add_subdirectory(${part})
endforeach()
