<?xml version="1.0"?>
<package format="2">
  <name>surface_teleop</name>
  <version>0.1.0</version>
  <description>
    On-board flight stack for MAV tele-operation constrained on virtual surfaces
    (cylinder, plane, tunnel) for the inspection of infrastructures, after Dietrich,
    Marzat et al., ETFA 2020.
  </description>
  <maintainer email="surface-teleop@inspection-robotics.org">surface_teleop developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>stereo_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>message_filters</depend>
  <depend>libopencv-dev</depend>
  <depend>zlib</depend>
  <depend>rviz</depend>
  <depend>roslib</depend>
  <depend>yaml-cpp</depend>
  <depend>openssl</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>urdfdom</test_depend>
  <build_depend>qtbase5-dev</build_depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <export>
    <rviz plugin="${prefix}/plugin_description.xml"/>
  </export>
</package>
