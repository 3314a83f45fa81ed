<launch>
  <!-- Everything that runs on the NUC: the autopilot bridge (simulated M100, or DJI's dji_sdk
       node started separately on the real vehicle), localization (stereo visual odometry fused
       with the IMU and the height sensors by the state estimator, or the simulator's truth),
       dense stereo depth, the TSDF map and the surface controller. -->
  <arg name="autopilot" default="sim" doc="sim: start m100_sim here | dji: a real dji_sdk node"/>
  <arg name="surface" default="cylinder" doc="config/surfaces/SURFACE.yaml"/>
  <arg name="surface_file" default="$(find surface_teleop)/config/surfaces/$(arg surface).yaml"
       doc="any surface YAML (doc/surfaces.md); overrides surface"/>
  <arg name="scene_origin" default="$(eval surface if surface in ('cylinder', 'plane', 'tunnel') else 'cylinder')"
       doc="sim: which structure of the warehouse stands at the map origin (cylinder | plane | tunnel)"/>
  <arg name="controller_config" default="$(find surface_teleop)/config/controller.yaml"/>
  <arg name="localization" default="vo"
       doc="vo: stereo_odometry + state_estimator | ground_truth: simulator truth through a noise and latency model (sim only)"/>
  <arg name="vo_config" default="$(find surface_teleop)/config/stereo_odometry.yaml"/>
  <arg name="estimator_config" default="$(find surface_teleop)/config/state_estimator.yaml"/>
  <arg name="sim_config" default="$(find surface_teleop)/config/m100_sim.yaml"/>
  <arg name="initial_pose_file" default=""
       doc="YAML with initial_pose (the take-off pose of base_link in map) for m100_sim, the VO and the estimator"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="seed" default="1" doc="sim: the simulator's randomness (launch/m100_sim.launch)"/>
  <arg name="camera" default="true" doc="sim: render the stereo pair (the VO needs it)"/>
  <arg name="perception" default="true" doc="stereo_depth on the stereo pair"/>
  <arg name="detector" default="false"
       doc="cylinder_detector on stereo_depth's cloud: proposes the surface before take-off"/>
  <arg name="detector_config" default="$(find surface_teleop)/config/cylinder_detector.yaml"/>
  <arg name="detector_mode" default="cylinder" doc="cylinder: the faced pillar | plane: the facade ahead"/>
  <arg name="detector_facade_relief_m" default="0.0"
       doc="the facade's depth relief, RMS (doc/cylinder_detector.md: detector/facade_relief_m)"/>
  <arg name="detector_anchor" default="false"
       doc="the detector runs in flight and its Accept anchors the localization on the structure, the surface unchanged"/>
  <arg name="detector_anchor_on_plan" default="false"
       doc="an anchored facade is tracked where the planned plane puts it (corrects the drift since take-off), not where it was seen (doc/cylinder_detector.md: anchor_on_plan)"/>
  <arg name="scene_file" default="$(find surface_teleop)/config/scenes/warehouse.yaml"
       doc="sim: what the camera sees (doc/scenes.md)"/>
  <arg name="mapping" default="true"
       doc="tsdf_mapper on stereo_depth's disparity (needs perception): /map/mesh, ~save_map"/>
  <arg name="mapper_config" default="$(find surface_teleop)/config/tsdf_mapper.yaml"/>
  <arg name="map_directory" default="" doc="where tsdf_mapper's ~save_map writes; empty: the config's"/>
  <arg name="auth" default="true"
       doc="authenticated command link (doc/command_link.md); false: anyone on the network commands"/>
  <arg name="key_file" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/surface_teleop/command_link.key')"
       doc="the pre-shared key file (mode 0600), the same as the ground station's: scripts/command_key"/>

  <group if="$(eval autopilot == 'sim')">
    <include file="$(find surface_teleop)/launch/m100_sim.launch">
      <arg name="config" value="$(arg sim_config)"/>
      <arg name="real_time_factor" value="$(arg real_time_factor)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="localization" value="$(eval 'ground_truth' if localization == 'ground_truth' else 'none')"/>
      <arg name="camera" value="$(eval str(camera).lower() == 'true' or localization == 'vo')"/>
      <!-- the warehouse has the three missions' structures; scene_origin says which is here -->
      <arg name="scene_origin" value="$(arg scene_origin)"/>
      <arg name="scene_file" value="$(arg scene_file)"/>
    </include>
    <rosparam if="$(eval initial_pose_file != '')" ns="m100_sim" command="load"
              file="$(arg initial_pose_file)"/>
  </group>

  <group if="$(eval localization == 'vo')">
    <node pkg="surface_teleop" type="stereo_odometry" name="stereo_odometry" output="screen">
      <rosparam command="load" file="$(arg vo_config)"/>
      <rosparam if="$(eval initial_pose_file != '')" command="load" file="$(arg initial_pose_file)"/>
    </node>
    <node pkg="surface_teleop" type="state_estimator" name="state_estimator" output="screen">
      <rosparam command="load" file="$(arg estimator_config)"/>
      <rosparam if="$(eval initial_pose_file != '')" command="load" file="$(arg initial_pose_file)"/>
    </node>
  </group>

  <node if="$(arg perception)" pkg="surface_teleop" type="stereo_depth" name="stereo_depth"
        output="screen"/>
  <!-- About 6 ms of one core per 5 Hz depth frame and 4 ms per 1 Hz mesh update (bench mapping) -->
  <node if="$(eval str(mapping).lower() == 'true' and str(perception).lower() == 'true')"
        pkg="surface_teleop" type="tsdf_mapper" name="tsdf_mapper" output="screen">
    <rosparam command="load" file="$(arg mapper_config)"/>
    <param if="$(eval map_directory != '')" name="save_directory" value="$(arg map_directory)"/>
  </node>

  <node if="$(eval str(perception).lower() == 'true' and str(detector).lower() == 'true')" pkg="surface_teleop" type="cylinder_detector"
        name="cylinder_detector" output="screen">
    <rosparam command="load" file="$(arg detector_config)"/>
    <param name="mode" value="$(arg detector_mode)"/>
    <param name="detector/facade_relief_m" value="$(arg detector_facade_relief_m)"/>
    <param if="$(arg detector_anchor)" name="detect_in_flight" value="true"/>
    <param if="$(arg detector_anchor)" name="accept_sets_surface" value="false"/>
    <param name="anchor_on_plan" value="$(arg detector_anchor_on_plan)"/>
    <!-- the anchored facade spans the planned surface, beyond what was seen when accepted -->
    <param if="$(arg detector_anchor)" name="tracker/facade_margin_m" value="10.0"/>
    <!-- and faces along the planned plane (a fix far along it carries the seen heading's error) -->
    <param if="$(arg detector_anchor)" name="anchor_parallel_to_plan" value="true"/>
    <!-- Accept signs its set_surface with key 3 (doc/command_link.md). -->
    <param name="auth/enabled" value="$(arg auth)"/>
    <param name="auth/key_file" value="$(arg key_file)"/>
    <param name="auth/key_id" value="3"/>
  </node>

  <node pkg="surface_teleop" type="surface_controller" name="surface_controller" output="screen"
        required="true">
    <rosparam command="load" file="$(arg controller_config)"/>
    <rosparam command="load" file="$(arg surface_file)"/>
    <param name="auth/enabled" value="$(arg auth)"/>
    <param name="auth/key_file" value="$(arg key_file)"/>
  </node>
</launch>
