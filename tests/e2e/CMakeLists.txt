# End to end: the real edgegrasp-server process with TLS and the shipped models, real robot
# clients with latents from the edge firmware's own encoder (edgegrasp-encode), openssl s_client
# as an independent TLS client, promtool on the real /metrics.
if(NOT (TARGET edgegrasp-server AND TARGET edgegrasp-encode AND TARGET edgegrasp-edge))
  message(FATAL_ERROR "tests/e2e: needs edgegrasp-server, edgegrasp-encode and edgegrasp-edge "
                      "(tests/ adds this part only where the server is built)")
endif()
edgegrasp_add_test(e2e_server_test SOURCES server_e2e_test.cpp
  LIBS edgegrasp::link edgegrasp::server_infer edgegrasp::test_support)
add_dependencies(e2e_server_test edgegrasp-server edgegrasp-encode)
find_program(PROMTOOL promtool)
target_compile_definitions(e2e_server_test PRIVATE
  EDGEGRASP_SERVER_BIN="$<TARGET_FILE:edgegrasp-server>"
  EDGEGRASP_ENCODE_BIN="$<TARGET_FILE:edgegrasp-encode>"
  EDGEGRASP_PROMTOOL="$<IF:$<BOOL:${PROMTOOL}>,${PROMTOOL},>"
  EDGEGRASP_HAS_TORCH=$<BOOL:${EDGEGRASP_SERVER_TORCH}>)
if(TARGET edgegrasp-demo-client)
  add_dependencies(e2e_server_test edgegrasp-demo-client)
  target_compile_definitions(e2e_server_test PRIVATE
    EDGEGRASP_DEMO_CLIENT_BIN="$<TARGET_FILE:edgegrasp-demo-client>")
endif()

# The robot loop: edgegrasp-edge against the real server (TLS, shipped models).
find_package(nlohmann_json 3 REQUIRED)
edgegrasp_add_test(e2e_edge_loop_test SOURCES edge_loop_e2e_test.cpp
  LIBS edgegrasp::link nlohmann_json::nlohmann_json edgegrasp::test_support)
add_dependencies(e2e_edge_loop_test edgegrasp-server edgegrasp-edge)
target_compile_definitions(e2e_edge_loop_test PRIVATE
  EDGEGRASP_SERVER_BIN="$<TARGET_FILE:edgegrasp-server>"
  EDGEGRASP_EDGE_BIN="$<TARGET_FILE:edgegrasp-edge>"
  EDGEGRASP_HAS_TORCH=$<BOOL:${EDGEGRASP_SERVER_TORCH}>)
