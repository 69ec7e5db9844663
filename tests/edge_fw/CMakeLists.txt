edgegrasp_add_test(edge_fw_requantize_test SOURCES requantize_test.cpp
                   LIBS edgegrasp::edge_fw_kernels)
edgegrasp_add_test(edge_fw_reference_kernels_test SOURCES reference_conv2d_test.cpp
                   reference_add_test.cpp LIBS edgegrasp::edge_fw_kernels)
edgegrasp_add_test(edge_fw_optimized_conv2d_test SOURCES optimized_conv2d_test.cpp
                   LIBS edgegrasp::edge_fw_kernels)
