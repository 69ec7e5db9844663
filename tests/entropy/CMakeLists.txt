edgegrasp_add_test(entropy_coding_tables_test SOURCES coding_tables_test.cpp LIBS edgegrasp::entropy)
edgegrasp_add_test(entropy_rans_test SOURCES rans_known_streams_test.cpp rans_round_trip_test.cpp
                   rans_corruption_test.cpp LIBS edgegrasp::entropy)
