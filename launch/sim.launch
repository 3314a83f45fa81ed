<launch>
  <!-- The whole loop on one machine: simulated M100, on-board stack, and either a scripted
       operator (scenario:=cylinder|plane|tunnel) or you (scenario:=none, with a joystick).
         roslaunch surface_teleop sim.launch scenario:=plane rviz:=true -->
  <arg name="scenario" default="cylinder"
       doc="config/scenarios/SCENARIO.yaml flown by the scripted operator; none: fly it yourself"/>
  <arg name="surface" default="$(eval scenario if scenario != 'none' else 'cylinder')"
       doc="config/surfaces/SURFACE.yaml"/>
  <arg name="surface_file" default="$(find surface_teleop)/config/surfaces/$(arg surface).yaml"
       doc="any surface YAML (doc/surfaces.md); overrides surface"/>
  <arg name="scene_origin" default="$(eval surface if surface in ('cylinder', 'plane', 'tunnel') else 'cylinder')"
       doc="which structure of the warehouse stands at the map origin (cylinder | plane | tunnel)"/>
  <arg name="localization" default="vo" doc="vo: stereo_odometry + state_estimator | ground_truth"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false" doc="rosbag of every topic but images, in output_dir"/>
  <arg name="output_dir" default="" doc="where flight_evaluator and the operator write the run"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="seed" default="1"
       doc="the simulator's randomness (disturbances, sensor noise; the ground-truth localization's noise draws from seed + 5)"/>
  <arg name="perception" default="true" doc="stereo depth (and the camera's rendering) on"/>
  <arg name="detect" default="$(eval scenario == 'cylinder' and str(perception).lower() == 'true')"
       doc="start on the ground: the scripted operator accepts cylinder_detector's candidate before
            take-off (needs perception); false: fly surface_file as given"/>
  <arg name="detect_type" default="$(eval 'plane' if scenario == 'plane' else 'cylinder')"
       doc="with detect: what the detector looks for and the operator accepts: cylinder (the faced
            pillar) | plane (the facade ahead; from the plane mission's take-off pose the
            mezzanine's front comes out 16-24 cm too deep, doc/cylinder_detector.md)"/>
  <arg name="anchor" default="$(eval scenario == 'plane' and str(perception).lower() == 'true' and localization == 'vo')"
       doc="on the surface, before the segments, the scripted operator accepts cylinder_detector's
            facade (detect_type) as an anchor: the planned surface stays, the structure's position
            fixes hold the VO's drift (doc/cylinder_detector.md, 'Anchors'); overrides detect"/>
  <arg name="anchor_on_plan" default="true"
       doc="the anchored facade is placed where the planned plane says it is (its fixes correct the
            VO's drift since take-off, and it is referenced over the views along it) rather than
            where it was seen (they hold it; doc/cylinder_detector.md, 'Anchors')"/>
  <arg name="mapping" default="true" doc="tsdf_mapper (needs perception); its map is saved to
       output_dir after the segments"/>
  <arg name="joystick" default="true" doc="with scenario:=none, start ground_station_joystick"/>
  <arg name="input" default="joystick" doc="its input: joystick | sbus | keyboard"/>
  <arg name="device" default="" doc="its device (default /dev/input/js0, /dev/ttyUSB0)"/>
  <arg name="sim_config" default="$(find surface_teleop)/config/m100_sim.yaml"/>
  <arg name="controller_config" default="$(find surface_teleop)/config/controller.yaml"/>
  <arg name="scenario_file" default="$(find surface_teleop)/config/scenarios/$(arg scenario).yaml"/>
  <arg name="initial_pose_file" default="$(eval scenario_file if scenario != 'none' else '')"
       doc="YAML with initial_pose (the take-off pose); the scenario's by default"/>
  <arg name="auth" default="true" doc="authenticated command link (doc/command_link.md)"/>
  <arg name="key_file" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/surface_teleop/command_link.key')"
       doc="the pre-shared key file: created (mode 0600) when missing, one machine here"/>

  <!-- Evaluated before any node starts: the key exists when the controller reads it. -->
  <param if="$(arg auth)" name="command_link/key_file"
         command="$(find surface_teleop)/scripts/command_key ensure $(arg key_file)"/>

  <include file="$(find surface_teleop)/launch/onboard.launch">
    <arg name="autopilot" value="sim"/>
    <arg name="surface" value="$(arg surface)"/>
    <arg name="surface_file" value="$(arg surface_file)"/>
    <arg name="scene_origin" value="$(arg scene_origin)"/>
    <arg name="localization" value="$(arg localization)"/>
    <arg name="sim_config" value="$(arg sim_config)"/>
    <arg name="controller_config" value="$(arg controller_config)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="perception" value="$(arg perception)"/>
    <arg name="detector" value="$(eval str(detect).lower() == 'true' or str(anchor).lower() == 'true')"/>
    <arg name="detector_mode" value="$(arg detect_type)"/>
    <arg name="detector_anchor" value="$(arg anchor)"/>
    <arg name="detector_anchor_on_plan" value="$(arg anchor_on_plan)"/>
    <!-- the mezzanine's front: its edge beam, the columns 7.5-32.5 cm behind it, the railing -->
    <arg name="detector_facade_relief_m" value="$(eval 0.1 if scenario == 'plane' else 0.0)"/>
    <arg name="mapping" value="$(arg mapping)"/>
    <arg name="map_directory" value="$(arg output_dir)"/>
    <arg name="initial_pose_file" value="$(arg initial_pose_file)"/>
    <arg name="auth" value="$(arg auth)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>

  <node if="$(eval scenario != 'none')" pkg="surface_teleop" type="scripted_operator"
        name="scripted_operator" output="screen">
    <rosparam command="load" file="$(arg scenario_file)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="detect_surface" value="$(eval str(detect).lower() == 'true' or str(anchor).lower() == 'true')"/>
    <param name="detect_type" value="$(arg detect_type)"/>
    <param name="detect_phase" value="$(eval 'surface' if str(anchor).lower() == 'true' else 'ground')"/>
    <param name="save_map" value="$(eval output_dir != '' and str(mapping).lower() == 'true' and str(perception).lower() == 'true')"/>
    <param name="auth/enabled" value="$(arg auth)"/>
    <param name="auth/key_file" value="$(arg key_file)"/>
    <param name="auth/key_id" value="1"/>
  </node>

  <node if="$(eval output_dir != '')" pkg="surface_teleop" type="flight_evaluator"
        name="flight_evaluator" output="screen">
    <param name="output_dir" value="$(arg output_dir)"/>
    <!-- read by the evaluator's own parser, not through the controller's reader -->
    <param name="surface_file" value="$(arg surface_file)"/>
  </node>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-a -x '/stereo/(.*)' -o $(arg output_dir)/flight"/>

  <include file="$(find surface_teleop)/launch/ground_station.launch">
    <arg name="rviz" value="$(arg rviz)"/>
    <!-- a scripted operator already publishes /teleop/command: no second source -->
    <arg name="joystick"
         value="$(eval 'true' if scenario == 'none' and str(joystick).lower() == 'true' else 'false')"/>
    <arg name="input" value="$(arg input)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="auth" value="$(arg auth)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>
</launch>
