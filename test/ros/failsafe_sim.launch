<launch>
  <!-- The flight of test/ros/failsafe_*.test: the simulated M100 beside the plane of
       config/surfaces/plane.yaml, 0.8 m from it, on ground-truth localization, nothing rendered,
       no scripted operator (test/ros/failsafe_check.py is the operator). -->
  <arg name="real_time_factor" default="$(optenv SURFACE_TELEOP_RTF 2.0)"/>
  <include file="$(find surface_teleop)/launch/sim.launch">
    <arg name="scenario" value="none"/>
    <arg name="joystick" value="false"/>
    <arg name="surface" value="plane"/>
    <arg name="initial_pose_file" value="$(find surface_teleop)/test/ros/failsafe_pose.yaml"/>
    <arg name="localization" value="ground_truth"/>
    <arg name="perception" value="false"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>
</launch>
