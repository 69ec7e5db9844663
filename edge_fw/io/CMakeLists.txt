# edgegrasp::edge_fw_io: image files for the encode tool and the tests (PPM). Kept out of
# edgegrasp::edge_fw so the firmware's encoder core holds no file formats.
add_library(edgegrasp_edge_fw_io src/ppm_file.cpp)
add_library(edgegrasp::edge_fw_io ALIAS edgegrasp_edge_fw_io)
target_include_directories(edgegrasp_edge_fw_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgegrasp_edge_fw_io
  PUBLIC edgegrasp::edge_fw_result
  PRIVATE edgegrasp::hal_ppm edgegrasp::warnings)
