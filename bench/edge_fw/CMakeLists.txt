# Whole-encoder latency: our int8 firmware vs XNNPACK QS8/QC8 operators on the same layers and
# OpenCV DNN running the same network in float, in one run, with ratios and a per-layer table.
find_package(OpenCV QUIET COMPONENTS core dnn)
find_library(EDGEGRASP_XNNPACK_LIB XNNPACK)
find_library(EDGEGRASP_PTHREADPOOL_LIB pthreadpool)
if(OpenCV_FOUND AND EDGEGRASP_XNNPACK_LIB AND EDGEGRASP_PTHREADPOOL_LIB)
  add_executable(bench_edge_encoder encoder_bench.cpp vnni_peak.cpp)
  set_source_files_properties(vnni_peak.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512vnni")
  target_link_libraries(bench_edge_encoder PRIVATE edgegrasp::edge_fw benchmark::benchmark
                        ${OpenCV_LIBS} ${EDGEGRASP_XNNPACK_LIB} ${EDGEGRASP_PTHREADPOOL_LIB}
                        Threads::Threads edgegrasp::warnings)
  target_include_directories(bench_edge_encoder SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(bench_edge_encoder PRIVATE
    EDGEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(STATUS "bench/edge_fw: OpenCV dnn or XNNPACK missing, bench_edge_encoder not built")
endif()
