edgegrasp_add_test(link_robot_link_test SOURCES robot_link_test.cpp LIBS edgegrasp::link)
