# edgegrasp::edge_offload — the bandwidth-adaptive offloading decision (AUTO): which option
# (LATENT point, JPEG, RAW, LOCAL) each frame takes. Pure logic, caller-owned clock; the standard
# library and Eigen (header-only) only, so it builds for every target.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(edgegrasp_edge_offload
  src/option.cpp
  src/ewma.cpp
  src/throughput_estimator.cpp
  src/latency_model.cpp
  src/eligibility.cpp
  src/switch_rule.cpp
  src/probe_scheduler.cpp
  src/decision.cpp
  src/decision_json.cpp
  src/selector.cpp)
add_library(edgegrasp::edge_offload ALIAS edgegrasp_edge_offload)
target_include_directories(edgegrasp_edge_offload PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(edgegrasp_edge_offload PUBLIC cxx_std_20)
# Eigen stays an implementation detail (only latency_model.cpp includes it).
target_link_libraries(edgegrasp_edge_offload PRIVATE Eigen3::Eigen edgegrasp::warnings)
