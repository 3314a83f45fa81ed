# ground_truth_localization parameters (private namespace), defaults of the Config.
position_noise_m: 0.01
velocity_noise_mps: 0.01
orientation_noise_rad: 0.003       # DJI's attitude estimate: about 0.2 deg
orientation_bias_roll_rad: 0.0     # a constant tilt of the reported attitude (and of its tf)
orientation_bias_pitch_rad: 0.0
angular_velocity_noise_rad_s: 0.0
latency_s: 0.05
seed: 6
publish_tf: true
