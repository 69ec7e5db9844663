edgegrasp_add_test(server_batcher_test SOURCES dynamic_batcher_test.cpp
  LIBS edgegrasp::server_batch)
