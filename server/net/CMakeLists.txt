add_library(edgegrasp_server_net
  src/allowlist.cpp
  src/model_catalog.cpp
  src/peer_identity.cpp
  src/tls_config.cpp
  src/session.cpp
  src/server.cpp)
add_library(edgegrasp::server_net ALIAS edgegrasp_server_net)
target_include_directories(edgegrasp_server_net PUBLIC include)
target_link_libraries(edgegrasp_server_net
  PUBLIC edgegrasp::protocol edgegrasp::tls edgegrasp::server_metrics edgegrasp::server_support Boost::headers OpenSSL::SSL OpenSSL::Crypto
         Threads::Threads
  PRIVATE fmt::fmt spdlog::spdlog edgegrasp::warnings)
