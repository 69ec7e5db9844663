# edge_fw/io: PPM image files.
edgegrasp_add_test(edge_fw_ppm_file_test SOURCES ppm_file_test.cpp LIBS edgegrasp::edge_fw_io)
