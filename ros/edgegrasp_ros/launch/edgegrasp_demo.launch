<!-- Try the node without hardware: edgegrasp_camera plays a folder of PPM/PGM images (source:=/path)
     or the synthetic scenes (the default) on /camera/image_raw; edgegrasp_edge sends each image to
     a running edgegrasp-server and publishes /edgegrasp_edge/grasps, /markers and /annotated.
       roslaunch edgegrasp_ros edgegrasp_demo.launch repo:=$PWD pki:=/tmp/pki port:=7443
     With a real camera driver instead, leave the player out (camera:=false) and point image at
     its topic (image:=/usb_cam/image_raw). -->
<launch>
  <arg name="repo" doc="the edgegrasp checkout (models, calibration)"/>
  <arg name="pki" doc="folder made by scripts/make-certs.sh (ca.crt, devices/DEVICE.crt/.key)"/>
  <arg name="device" default="robot-1"/>
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="7443"/>
  <arg name="scheme" default="latent"/>
  <arg name="point" default="1"/>
  <arg name="calibration" default="$(arg repo)/edge_fw/app/config/sim_camera.json"/>
  <arg name="camera" default="true" doc="start edgegrasp_camera"/>
  <arg name="source" default="synthetic" doc="synthetic, or a folder of .ppm/.pgm images"/>
  <arg name="rate" default="2.0"/>
  <arg name="image" default="/camera/image_raw"/>
  <arg name="rviz" default="false"/>

  <group ns="camera" if="$(arg camera)">
    <node pkg="edgegrasp_ros" type="edgegrasp_camera" name="edgegrasp_camera" output="screen">
      <param name="source" value="$(arg source)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="frame_id" value="camera_optical"/>
    </node>
  </group>

  <node pkg="edgegrasp_ros" type="edgegrasp_edge" name="edgegrasp_edge" output="screen">
    <rosparam command="load" file="$(find edgegrasp_ros)/config/edge.yaml"/>
    <param name="host" value="$(arg host)"/>
    <param name="port" value="$(arg port)"/>
    <param name="ca" value="$(arg pki)/ca.crt"/>
    <param name="cert" value="$(arg pki)/devices/$(arg device).crt"/>
    <param name="key" value="$(arg pki)/devices/$(arg device).key"/>
    <param name="device" value="$(arg device)"/>
    <param name="scheme" value="$(arg scheme)"/>
    <param name="point" value="$(arg point)"/>
    <param name="models" value="$(arg repo)/models/codec"/>
    <param name="calibration" value="$(arg calibration)"/>
    <remap from="image" to="$(arg image)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"/>
</launch>
