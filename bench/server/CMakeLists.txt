# Whole-system load/latency benchmark of edgegrasp-server (run by bench/server/run_load.sh).
find_package(CLI11 REQUIRED)
add_executable(edgegrasp-loadgen load_generator.cpp)
target_link_libraries(edgegrasp-loadgen PRIVATE edgegrasp::protocol edgegrasp::link
  edgegrasp::edge_fw CLI11::CLI11 fmt::fmt Boost::headers OpenSSL::SSL edgegrasp::warnings)

# Decode + detect per frame on each backend (Google Benchmark; ratios vs baselines in the run).
if(TARGET edgegrasp::edge_fw AND TARGET edgegrasp::server_infer)
  find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs)
  add_executable(bench_decode_detect bench_decode_detect.cpp)
  target_link_libraries(bench_decode_detect PRIVATE edgegrasp::edge_fw edgegrasp::server_infer
    edgegrasp::detect benchmark::benchmark ${OpenCV_LIBS} edgegrasp::warnings)
  target_include_directories(bench_decode_detect SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(bench_decode_detect PRIVATE
    EDGEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  edgegrasp_use_tcmalloc(bench_decode_detect)
endif()
