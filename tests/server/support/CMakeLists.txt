edgegrasp_add_test(server_log_throttle_test SOURCES log_throttle_test.cpp
  LIBS edgegrasp::server_support)
edgegrasp_add_test(server_resilient_acceptor_test SOURCES resilient_acceptor_test.cpp
  LIBS edgegrasp::server_support)
