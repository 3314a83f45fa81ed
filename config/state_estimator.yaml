# state_estimator parameters (private namespace). Every value here is the default of the
# matching field; doc/state_estimator.md describes each one. floor_z_m and takeoff_z_m are not
# set here: they default to initial_pose/z.
# initial_pose: the take-off pose, z of the floor under base_link (as m100_sim's); base_link
# starts landed_base_height_m above it.
initial_pose: {x: 0.0, y: 0.0, z: 0.0, yaw: 0.0}
landed_base_height_m: 0.148
publish_tf: true
status_rate_hz: 10.0
map_frame: map
base_frame: base_link
imu_topic: /dji_sdk/imu
vo_topic: /vo/odometry
vo_status_topic: /stereo_odometry/status
laser_topic: /laser_height
height_topic: /dji_sdk/height_above_takeoff
flight_status_topic: /dji_sdk/flight_status
attitude_topic: /dji_sdk/attitude
odometry_topic: /state/odometry
position_fix_topic: /structure/position_fix

# IMU noise model (as config/m100_sim.yaml's imu block) and gravity.
gravity_mps2: 9.81
gyro_noise_density_rad_s_sqrt_hz: 0.0003394
gyro_random_walk_rad_s2_sqrt_hz: 3.8785e-5
accel_noise_density_mps2_sqrt_hz: 0.004
accel_random_walk_mps3_sqrt_hz: 0.006
# Barometer bias: first-order Gauss-Markov (the simulator's drift: 0.15 m, 60 s).
baro_bias_sigma_m: 0.15
baro_bias_correlation_time_s: 60.0
# The VO's position drift as a random walk of its frame (0: the VO pose is absolute).
vo_drift_random_walk_m_sqrt_s: 0.01

# Initial uncertainty at the take-off pose (biases: the IMU's turn-on sigmas).
initial_position_std_m: 0.02
initial_velocity_std_mps: 0.05
initial_tilt_std_rad: 0.02
initial_yaw_std_rad: 0.02
initial_accel_bias_std_mps2: 0.196
initial_gyro_bias_std_rad_s: 0.0087
leveling_samples: 0

buffer_duration_s: 1.0

vo_covariance_scale: 1.0
vo_position_std_floor_m: 0.005
vo_rotation_std_floor_rad: 0.002
vo_gate_probability: 0.9999
vo_reset_after_rejections: 10
vo_request_reanchor: true    # ask the VO to re-anchor on the estimate before resetting to it
vo_fuse_without_height: true # a refused VO pose is tried again without its z (the laser holds z)
vo_height_sensor_window_s: 0.5
vo_reset_covariance_scale: 4.0
vo_noise_inflation_decay: 0.95
vo_max_noise_inflation: 1000.0
vo_timeout_s: 0.3
lost_timeout_s: 3.0
# This many VO LOST episodes within the window: DEGRADED (hold), LOST after lost_timeout_s (0: off)
vo_flicker_max_losses: 5
vo_flicker_window_s: 5.0
imu_timeout_s: 0.5

use_laser: true
laser_noise_m: 0.01
laser_min_range_m: 0.05
laser_max_range_m: 4.0
laser_offset_m: 0.148
laser_max_tilt_rad: 0.7
laser_gate_probability: 0.999

use_baro: true
baro_noise_m: 0.05
baro_gate_probability: 0.999

use_zero_velocity: true
zero_velocity_std_mps: 0.02
zero_velocity_period_s: 0.1
zero_velocity_gate_probability: 0.999
# A run of this many refused on the ground: the estimate runs away; velocity reset to 0 (0: never)
zero_velocity_reset_after_rejections: 5

use_attitude: false
attitude_tilt_std_rad: 0.05
attitude_gate_probability: 0.999

# Position fixes against the accepted structure (cylinder_detector's tracking).
use_position_fix: true
position_fix_max_std_m: 0.3
position_fix_std_floor_m: 0.01
position_fix_gate_probability: 0.999
position_fix_timeout_s: 2.0  # the VO's drift grows only this long after an accepted fix
