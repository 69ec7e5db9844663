# The robot side of `make demo` (until the full edge application exists): it sits above both
# halves, using the edge firmware's encoder and the protocol client, so it lives in neither.
find_package(CLI11 REQUIRED)
if(NOT (TARGET edgegrasp::edge_fw AND TARGET edgegrasp::link AND
        TARGET edgegrasp_detect_tools))
  message(STATUS "edgegrasp-demo-client needs edge_fw, server/client and the detect tools; skipped")
  return()
endif()
add_executable(edgegrasp-demo-client edgegrasp_demo_client.cpp)
target_link_libraries(edgegrasp-demo-client PRIVATE
  edgegrasp::edge_fw edgegrasp::link edgegrasp_detect_tools CLI11::CLI11 fmt::fmt
  edgegrasp::warnings)
edgegrasp_use_tcmalloc(edgegrasp-demo-client)
