# protocol: the wire format both sides speak (SPEC.md). Standard library only, no I/O.
add_library(edgegrasp_protocol
  src/crc32c.cpp
  src/error_code.cpp
  src/header.cpp
  src/messages.cpp
  src/message_view.cpp
  src/payload.cpp
  src/encoder.cpp
  src/parser.cpp)
add_library(edgegrasp::protocol ALIAS edgegrasp_protocol)
target_include_directories(edgegrasp_protocol PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_protocol PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_protocol PRIVATE edgegrasp::warnings)

add_executable(edgegrasp-proto tools/proto_roundtrip.cpp)
target_link_libraries(edgegrasp-proto PRIVATE edgegrasp::protocol edgegrasp::warnings)
