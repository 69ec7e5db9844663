edgegrasp_add_test(server_histogram_test SOURCES histogram_test.cpp
  LIBS edgegrasp::server_metrics)
edgegrasp_add_test(server_metrics_http_test SOURCES metrics_http_test.cpp
  LIBS edgegrasp::server_metrics)
find_program(PROMTOOL promtool)
target_compile_definitions(server_metrics_http_test PRIVATE
  EDGEGRASP_PROMTOOL="$<IF:$<BOOL:${PROMTOOL}>,${PROMTOOL},>")
