# Whole-system load/latency benchmark of edgegrasp-server (run by bench/server/run_load.sh).
find_package(CLI11 REQUIRED)
add_executable(edgegrasp-loadgen load_generator.cpp)
target_link_libraries(edgegrasp-loadgen PRIVATE edgegrasp::protocol edgegrasp::server_net
  edgegrasp::server_infer CLI11::CLI11 fmt::fmt Boost::headers OpenSSL::SSL edgegrasp::warnings)
