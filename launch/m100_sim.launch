<launch>
  <!-- The simulated DJI Matrice 100: m100_sim (the clock source: every other node runs on
       /clock; it also renders the stereo pair), the robot model for rviz and tf (the stereo
       optical frames come from the URDF), and optionally the ground-truth localization that
       stands in for the state estimator. -->
  <arg name="config" default="$(find surface_teleop)/config/m100_sim.yaml"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="seed" default="1"
       doc="disturbances, sensor and camera noise; the ground-truth localization's noise uses seed + 5"/>
  <arg name="localization" default="none" doc="none | ground_truth"/>
  <arg name="localization_config"
       default="$(find surface_teleop)/config/ground_truth_localization.yaml"/>
  <arg name="camera" default="true" doc="true | false: the simulated stereo pair (/stereo/*)"/>
  <arg name="scene" default="warehouse" doc="config/scenes/SCENE.yaml, what the camera sees"/>
  <arg name="scene_file" default="$(find surface_teleop)/config/scenes/$(arg scene).yaml"
       doc="any scene YAML (doc/scenes.md); overrides scene"/>
  <arg name="scene_origin" default="cylinder"
       doc="cylinder | plane | tunnel: which mission's structure stands at the map origin"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find surface_teleop)/urdf/m100.urdf"/>

  <node pkg="surface_teleop" type="m100_sim" name="m100_sim" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="camera/seed" value="$(arg seed)"/>
    <param name="camera/enabled" value="$(arg camera)"/>
    <param name="camera/scene_file" value="$(arg scene_file)"/>
    <param name="camera/scene_origin" value="$(arg scene_origin)"/>
  </node>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <node if="$(eval localization == 'ground_truth')" pkg="surface_teleop"
        type="ground_truth_localization" name="ground_truth_localization" output="screen">
    <rosparam command="load" file="$(arg localization_config)"/>
    <param name="seed" value="$(eval int(seed) + 5)"/>
  </node>
</launch>
