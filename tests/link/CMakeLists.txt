edgegrasp_add_test(link_robot_link_test PREFIX link. SOURCES robot_link_test.cpp LIBS edgegrasp::link)
