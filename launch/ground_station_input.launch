<!-- Operator input on the ground station: joystick, RC receiver over SBUS, or keyboard
     -> /teleop/command (50 Hz) and /teleop/link_status. See doc/ground_station_joystick.md. -->
<launch>
  <!-- joystick | sbus | keyboard (keyboard: fallback without a joystick; needs a terminal) -->
  <arg name="input" default="joystick"/>
  <!-- empty: /dev/input/js0 for joystick, /dev/ttyUSB0 for sbus -->
  <arg name="device" default=""/>
  <!-- stick mapping at start: vertical_surface | tunnel -->
  <arg name="mapping" default="vertical_surface"/>
  <!-- orientation mode at start: absolute | automatic -->
  <arg name="orientation_mode" default="absolute"/>
  <arg name="v_max_mps" default="0.5"/>
  <arg name="omega_max_radps" default="0.5"/>
  <arg name="config_dir" default="$(find surface_teleop)/config/teleop"/>
  <arg name="joystick_config" default="$(arg config_dir)/joystick.yaml"/>
  <arg name="sbus_config" default="$(arg config_dir)/sbus_calibration.yaml"/>
  <!-- authenticated commands (doc/command_link.md): the key file and this sender's key id -->
  <arg name="auth" default="true"/>
  <arg name="key_file" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/surface_teleop/command_link.key')"/>
  <arg name="key_id" default="1"/>

  <node pkg="surface_teleop" type="ground_station_joystick" name="ground_station_joystick"
        output="screen">
    <param name="input" value="$(arg input)"/>
    <param name="device" value="$(arg device)"/>
    <param name="stick_mapping" value="$(arg mapping)"/>
    <param name="orientation_mode" value="$(arg orientation_mode)"/>
    <param name="v_max_mps" value="$(arg v_max_mps)"/>
    <param name="omega_max_radps" value="$(arg omega_max_radps)"/>
    <rosparam ns="mappings/vertical_surface" command="load"
              file="$(arg config_dir)/vertical_surface.yaml"/>
    <rosparam ns="mappings/tunnel" command="load" file="$(arg config_dir)/tunnel.yaml"/>
    <rosparam ns="joystick" command="load" file="$(arg joystick_config)"/>
    <rosparam ns="sbus" command="load" file="$(arg sbus_config)"/>
    <param name="auth/enabled" value="$(arg auth)"/>
    <param name="auth/key_file" value="$(arg key_file)"/>
    <param name="auth/key_id" value="$(arg key_id)"/>
  </node>
</launch>
