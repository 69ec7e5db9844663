edgegrasp_add_test(edge_app_grasp_selector_test PREFIX app. SOURCES grasp_selector_test.cpp
                   LIBS edgegrasp::edge_app)
