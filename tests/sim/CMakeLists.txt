# Tests of the synthetic scene generator (sim/); plain std, so they also run under qemu.
edgegrasp_add_test(scene_geometry_test SOURCES geometry_test.cpp LIBS edgegrasp::scenes)
edgegrasp_add_test(scene_generator_test SOURCES scene_generator_test.cpp LIBS edgegrasp::scenes)
edgegrasp_add_test(scene_cornell_io_test SOURCES cornell_io_test.cpp LIBS edgegrasp::scenes)
