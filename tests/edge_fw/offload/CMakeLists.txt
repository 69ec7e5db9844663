# edgegrasp::edge_offload: one executable per concept. link_sim.hpp is the deterministic link
# simulation the selector's end-to-end tests share; json_check.hpp a tiny JSON validator.
foreach(concept IN ITEMS ewma throughput_estimator latency_model eligibility switch_rule
                         probe_scheduler selector decision_json rate_change)
  edgegrasp_add_test(edge_offload_${concept}_test PREFIX offload. SOURCES ${concept}_test.cpp
                     LIBS edgegrasp::edge_offload)
endforeach()
# Its own executable: it replaces the global operator new.
edgegrasp_add_test(edge_offload_selector_alloc_test PREFIX offload. SOURCES selector_alloc_test.cpp
                   LIBS edgegrasp::edge_offload)
