<?xml version="1.0"?>
<!-- Makes this folder a ROS package for roslaunch and rospack (no catkin: CMake builds the node
     with the rest of graspvs). Put the folder on ROS_PACKAGE_PATH (docs/ros.md):
       ROS_PACKAGE_PATH=$PWD/apps/graspvs_ros:/usr/share roslaunch graspvs_ros graspvs.launch ... -->
<package format="2">
  <name>graspvs_ros</name>
  <version>0.1.0</version>
  <description>graspvs' grasp CNN and learned visual servoing as a ROS 1 node: sensor_msgs/Image in,
    the grasp rectangle and a geometry_msgs/TwistStamped camera velocity out.</description>
  <maintainer email="graspvs@localhost">graspvs</maintainer>
  <license>none given (see the graspvs repository)</license>
  <depend>roscpp</depend>
  <depend>cv_bridge</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <export/>
</package>
