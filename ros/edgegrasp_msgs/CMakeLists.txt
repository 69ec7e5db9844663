# catkin workspaces only (ros/README.md): the usual message package. The plain CMake build
# (ros/CMakeLists.txt) generates the same headers itself and does not use this file.
cmake_minimum_required(VERSION 3.10)
project(edgegrasp_msgs)
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)
add_message_files(FILES Grasp.msg GraspArray.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)
