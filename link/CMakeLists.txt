# link: the robot's side of the connection (TLS 1.3 client, HELLO/FRAME/GRASPS/PING, reconnect
# with backoff). Built for every target: the edge application, the demo, the ROS node and the
# load generator use it. Depends on protocol, tls, Boost.Asio (headers) and OpenSSL only.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL 3 REQUIRED)
add_library(edgegrasp_link
  src/tls.cpp
  src/connection.cpp
  src/backoff.cpp
  src/tcp_info.cpp
  src/robot_link.cpp)
add_library(edgegrasp::link ALIAS edgegrasp_link)
target_include_directories(edgegrasp_link PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgegrasp_link
  PUBLIC edgegrasp::protocol edgegrasp::tls Boost::headers OpenSSL::SSL Threads::Threads
  PRIVATE edgegrasp::warnings)
