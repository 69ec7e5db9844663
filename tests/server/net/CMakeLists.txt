edgegrasp_add_test(server_allowlist_test SOURCES allowlist_test.cpp LIBS edgegrasp::server_net)
edgegrasp_add_test(server_session_test SOURCES session_test.cpp
  LIBS edgegrasp::server_net edgegrasp::link)
