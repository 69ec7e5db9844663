<?xml version="1.0"?>
<package format="2">
  <name>edgegrasp_ros</name>
  <version>0.1.0</version>
  <description>
    ROS 1 front end of the edgegrasp edge: sensor_msgs/Image in, encoded on the edge (int8 latent,
    JPEG or RAW) and sent to edgegrasp-server over TLS 1.3; grasps out as edgegrasp_msgs/GraspArray,
    visualization_msgs/MarkerArray and an annotated image. Built from the edgegrasp repository
    (ros/CMakeLists.txt); see ros/README.md.
  </description>
  <maintainer email="edgegrasp@example.invalid">edgegrasp</maintainer>
  <license>see the edgegrasp repository</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>edgegrasp_msgs</depend>
  <exec_depend>rviz</exec_depend>
</package>
