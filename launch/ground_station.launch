<launch>
  <!-- The operator's laptop: operator input (joystick, RC receiver over SBUS, or keyboard) and
       rviz with the operator panel. On another machine than the on-board side, set
       ROS_MASTER_URI to the NUC's master and ROS_IP to this machine's address first
       (doc/launch_files.md).
         roslaunch surface_teleop ground_station.launch input:=sbus device:=/dev/ttyUSB0 -->
  <arg name="rviz" default="true"/>
  <arg name="rviz_config" default="$(find surface_teleop)/config/rviz/ground_station.rviz"/>
  <arg name="joystick" default="true"
       doc="false: no operator input here (a scripted operator flies, or rviz only)"/>
  <!-- passed to launch/ground_station_input.launch, see doc/ground_station_joystick.md -->
  <arg name="input" default="joystick" doc="joystick | sbus | keyboard"/>
  <arg name="device" default="" doc="empty: /dev/input/js0 (joystick), /dev/ttyUSB0 (sbus)"/>
  <arg name="mapping" default="vertical_surface" doc="vertical_surface | tunnel"/>
  <arg name="orientation_mode" default="absolute" doc="absolute | automatic"/>
  <arg name="v_max_mps" default="0.5"/>
  <arg name="omega_max_radps" default="0.5"/>
  <arg name="config_dir" default="$(find surface_teleop)/config/teleop"/>
  <arg name="joystick_config" default="$(arg config_dir)/joystick.yaml"/>
  <arg name="sbus_config" default="$(arg config_dir)/sbus_calibration.yaml"/>
  <arg name="auth" default="true" doc="authenticated command link (doc/command_link.md)"/>
  <arg name="key_file" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/surface_teleop/command_link.key')"
       doc="the pre-shared key file (mode 0600), a copy of the on-board one"/>

  <include if="$(arg joystick)" file="$(find surface_teleop)/launch/ground_station_input.launch">
    <arg name="input" value="$(arg input)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="mapping" value="$(arg mapping)"/>
    <arg name="orientation_mode" value="$(arg orientation_mode)"/>
    <arg name="v_max_mps" value="$(arg v_max_mps)"/>
    <arg name="omega_max_radps" value="$(arg omega_max_radps)"/>
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="joystick_config" value="$(arg joystick_config)"/>
    <arg name="sbus_config" value="$(arg sbus_config)"/>
    <arg name="auth" value="$(arg auth)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>

  <!-- The operator panel signs its mission actions with key 2 (doc/command_link.md). -->
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)">
    <param name="auth/enabled" value="$(arg auth)"/>
    <param name="auth/key_file" value="$(arg key_file)"/>
    <param name="auth/key_id" value="2"/>
  </node>
</launch>
