# tls: what both ends of the robots' connection do alike with OpenSSL: a TLS 1.3-only context
# loaded from the deployment's PEM files, and the optional key log for decrypting a capture.
# The robot's link and the server's net layer each add their own side's rules on top.
# Built for every target (the edge boards link it through link/).
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL 3 REQUIRED)
add_library(edgegrasp_tls
  src/context.cpp
  src/keylog.cpp)
add_library(edgegrasp::tls ALIAS edgegrasp_tls)
target_include_directories(edgegrasp_tls PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgegrasp_tls
  PUBLIC Boost::headers OpenSSL::SSL OpenSSL::Crypto Threads::Threads
  PRIVATE edgegrasp::warnings)
