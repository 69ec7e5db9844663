# PREFIX entropy.: `ctest -R entropy` selects these.
edgegrasp_add_test(entropy_coding_tables_test PREFIX entropy. SOURCES coding_tables_test.cpp
                   LIBS edgegrasp::entropy)
edgegrasp_add_test(entropy_rans_test PREFIX entropy. SOURCES rans_known_streams_test.cpp
                   rans_round_trip_test.cpp rans_corruption_test.cpp
                   LIBS edgegrasp::entropy edgegrasp::test_support)
edgegrasp_add_test(entropy_rans_indexed_test PREFIX entropy. SOURCES rans_indexed_test.cpp
                   LIBS edgegrasp::entropy edgegrasp::test_support)
