# Tests mirror edge_fw/: one folder per source folder (kernels/, model/, codec/, io/, tools/,
# offload/, calib/, app/). The ctest names are the gtest names (no prefix), so moving a file
# between folders renames no test. Here: the edge's one Result<T> (edge_fw/include/.../result.hpp)
# and golden_files.hpp, the golden-vector reader the model/ and codec/ tests share.
edgegrasp_add_test(edge_fw_result_test SOURCES result_test.cpp LIBS edgegrasp::edge_fw_result)
add_subdirectory(kernels)
add_subdirectory(model)
add_subdirectory(codec)
add_subdirectory(io)
add_subdirectory(tools)
add_subdirectory(offload)
add_subdirectory(calib)
add_subdirectory(app)
