<!-- graspvs_ros (docs/ros.md), without catkin: put apps/graspvs_ros on ROS_PACKAGE_PATH, then
       ROS_PACKAGE_PATH=$PWD/apps/graspvs_ros:/usr/share roslaunch graspvs_ros graspvs.launch \
         grasp_checkpoint:=runs/grasp_sample image:=/camera/image_raw
     or give the file: roslaunch apps/graspvs_ros/launch/graspvs.launch ... (the package must still
     be on ROS_PACKAGE_PATH). Relative paths are relative to the folder roslaunch starts in. -->
<launch>
  <arg name="grasp_checkpoint" default="" doc="grasp run folder or .pt (optional with vs_checkpoint)"/>
  <arg name="vs_checkpoint" default="" doc="VS run folder or .pt: publishes ~velocity"/>
  <arg name="desired_image" default="" doc="the desired view, a file (else the topic `desired`)"/>
  <arg name="lambda_linear" default="" doc="gain on the linear velocity (empty: servo.lambda_linear's default)"/>
  <arg name="lambda_angular" default="" doc="gain on the angular velocity (empty: servo.lambda_angular's default)"/>
  <arg name="threads" default="1" doc="LibTorch threads"/>
  <arg name="max_image_pixels" default="" doc="largest image taken (empty: graspvs' 50,000,000)"/>
  <arg name="image" default="image" doc="the camera's sensor_msgs/Image topic"/>
  <arg name="desired" default="desired" doc="the desired view's topic"/>
  <arg name="name" default="graspvs_ros" doc="node name: topics are /NAME/grasp, ..."/>
  <arg name="bin" default="$(optenv GRASPVS_ROS_BIN)" doc="the graspvs_ros binary (default: the environment's GRASPVS_ROS_BIN, the node's env below would otherwise overwrite it; empty: bin/graspvs_ros of an install, else build/graspvs_ros of this tree)"/>
  <arg name="cwd" default="$(optenv PWD .)" doc="where relative paths resolve"/>
  <arg name="output" default="screen"/>

  <node name="$(arg name)" pkg="graspvs_ros" type="graspvs_ros_node" output="$(arg output)" required="true">
    <env name="GRASPVS_ROS_BIN" value="$(arg bin)"/>
    <env name="GRASPVS_ROS_CWD" value="$(arg cwd)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="desired" to="$(arg desired)"/>
    <param name="grasp_checkpoint" type="str" value="$(arg grasp_checkpoint)"/>
    <param name="vs_checkpoint" type="str" value="$(arg vs_checkpoint)"/>
    <param name="desired_image" type="str" value="$(arg desired_image)"/>
    <param name="threads" type="int" value="$(arg threads)"/>
    <param if="$(eval lambda_linear != '')" name="lambda_linear" type="double" value="$(arg lambda_linear)"/>
    <param if="$(eval lambda_angular != '')" name="lambda_angular" type="double" value="$(arg lambda_angular)"/>
    <param if="$(eval max_image_pixels != '')" name="max_image_pixels" type="int" value="$(arg max_image_pixels)"/>
  </node>
</launch>
