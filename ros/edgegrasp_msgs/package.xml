<?xml version="1.0"?>
<package format="2">
  <name>edgegrasp_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the edgegrasp ROS node: Grasp and GraspArray.</description>
  <maintainer email="edgegrasp@example.invalid">edgegrasp</maintainer>
  <license>see the edgegrasp repository</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
