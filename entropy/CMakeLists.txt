# edgegrasp::entropy — the rANS coder of models/FORMAT.md section 3 (encoder, decoder, tables).
# Standard library only: the edge firmware and the server both link it.
add_library(edgegrasp_entropy
  src/error.cpp
  src/coding_tables.cpp
  src/rans_encoder.cpp
  src/rans_decoder.cpp)
add_library(edgegrasp::entropy ALIAS edgegrasp_entropy)
target_include_directories(edgegrasp_entropy PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_entropy PUBLIC cxx_std_20)
target_link_libraries(edgegrasp_entropy PRIVATE edgegrasp::warnings)
