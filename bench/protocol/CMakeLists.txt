add_executable(bench_protocol_parse bench_parse.cpp)
target_include_directories(bench_protocol_parse PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_protocol_parse PRIVATE edgegrasp::protocol edgegrasp::test_support
                                                   benchmark::benchmark
                                                   edgegrasp::warnings)
