# Tests mirror int8/: kernels/, model/, codec/. The ctest names are the gtest names (no prefix).
# Here: the runtime's Result<T> (int8/include/.../result.hpp).
edgegrasp_add_test(int8_result_test SOURCES result_test.cpp LIBS edgegrasp::int8_result)
add_subdirectory(kernels)
add_subdirectory(model)
add_subdirectory(codec)
