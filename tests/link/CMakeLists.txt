edgegrasp_add_test(link_robot_link_test PREFIX link. SOURCES robot_link_test.cpp LIBS edgegrasp::link)
edgegrasp_add_test(link_connection_test PREFIX link. SOURCES connection_test.cpp LIBS edgegrasp::link)
# Its own executable: it replaces the global operator new (allocations of send()).
edgegrasp_add_test(link_send_alloc_test PREFIX link. SOURCES send_alloc_test.cpp LIBS edgegrasp::link)
