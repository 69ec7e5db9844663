# Tests mirror edge_fw/: one folder per source folder (codec/, io/, tools/, offload/, calib/, app/).
# The ctest names are the gtest names (no prefix), so moving a file between folders renames no
# test. The int8 runtime the encoder runs on (kernels, model loader, graph runner, Result) is
# tested in tests/int8; the golden-vector reader is test_support's golden_files.hpp.
add_subdirectory(codec)
add_subdirectory(io)
add_subdirectory(tools)
add_subdirectory(offload)
add_subdirectory(calib)
add_subdirectory(app)
