# The robot side of the protocol for e2e tests, the demo and the load generator.
add_library(edgegrasp_server_client src/client.cpp)
add_library(edgegrasp::server_client ALIAS edgegrasp_server_client)
target_include_directories(edgegrasp_server_client PUBLIC include)
target_link_libraries(edgegrasp_server_client
  PUBLIC edgegrasp::protocol edgegrasp::server_net Boost::headers OpenSSL::SSL
  PRIVATE edgegrasp::warnings)
