edgegrasp_add_test(server_allowlist_test SOURCES allowlist_test.cpp LIBS edgegrasp::server_net)
edgegrasp_add_test(server_session_test SOURCES session_test.cpp
  LIBS edgegrasp::server_net edgegrasp::link edgegrasp::test_support)
edgegrasp_add_test(server_session_limits_test SOURCES session_limits_test.cpp
  LIBS edgegrasp::server_net)
