# catkin workspaces only (ros/README.md): the nodes are built by ros/CMakeLists.txt (which adds
# the repository's edge parts); this file makes that a catkin package whose nodes land in the
# workspace's devel space, where rosrun and roslaunch find them.
cmake_minimum_required(VERSION 3.25)
project(edgegrasp_ros LANGUAGES C CXX)
find_package(catkin REQUIRED)
catkin_package()
set(EDGEGRASP_ROS_CATKIN ON)
# The checkout's ros/ folder, also when the workspace links to it.
get_filename_component(_edgegrasp_ros_dir "${CMAKE_CURRENT_SOURCE_DIR}/.." REALPATH)
add_subdirectory(${_edgegrasp_ros_dir} edgegrasp_ros_build)
