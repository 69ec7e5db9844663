add_library(edgegrasp_server_metrics
  src/histogram.cpp
  src/server_metrics.cpp
  src/prometheus_text.cpp
  src/http_server.cpp)
add_library(edgegrasp::server_metrics ALIAS edgegrasp_server_metrics)
target_include_directories(edgegrasp_server_metrics PUBLIC include)
target_link_libraries(edgegrasp_server_metrics
  PUBLIC Boost::headers Threads::Threads
  PRIVATE edgegrasp::server_support fmt::fmt edgegrasp::warnings)
