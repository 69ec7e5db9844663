find_package(CLI11 REQUIRED)
if(NOT TARGET edgegrasp::detect)  # the root adds detect/ before server/ whenever it adds server/
  message(FATAL_ERROR "edgegrasp-server needs edgegrasp::detect (detect/), which is missing")
endif()
add_executable(edgegrasp-server main.cpp)
target_link_libraries(edgegrasp-server PRIVATE
  edgegrasp::server_net edgegrasp::server_infer edgegrasp::server_metrics edgegrasp::detect
  CLI11::CLI11 spdlog::spdlog Boost::headers edgegrasp::warnings)
edgegrasp_use_tcmalloc(edgegrasp-server)
