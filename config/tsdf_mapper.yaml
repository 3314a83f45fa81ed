# tsdf_mapper (doc/tsdf_mapper.md): the on-board TSDF map and its mesh.
voxel_size_m: 0.05
truncation_m: 0.15        # three voxels
min_depth_m: 0.3
max_depth_m: 6.0          # the stereo depth error grows with z^2: 2.5 cm at 6 m per 0.05 px
full_weight_depth_m: 4.0  # farther observations weigh (4 m / z)^2
max_depth_step_ratio: 0.05  # depth-edge filter: a pixel with a depth within 4 px that differs
depth_edge_radius_px: 4     # from its own by more than 5 % is not integrated
min_point_z_m: -0.25        # points below the take-off floor (z = 0) are false matches: dropped
max_weight: 64.0
allocation_stride_px: 2
min_weight: 2.0           # observations a voxel needs before the mesh goes through it
mesh_rate_hz: 1.0
map_frame: map
tf_timeout_s: 0.2
save_directory: ""        # empty: $ROS_HOME (~/.ros)
status_period_s: 10.0
