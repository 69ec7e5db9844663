add_library(edgegrasp_server_support
  src/log_throttle.cpp
  src/resilient_acceptor.cpp)
add_library(edgegrasp::server_support ALIAS edgegrasp_server_support)
target_include_directories(edgegrasp_server_support PUBLIC include)
target_link_libraries(edgegrasp_server_support
  PUBLIC Boost::headers Threads::Threads
  PRIVATE fmt::fmt spdlog::spdlog edgegrasp::warnings)
