# surface_controller parameters (private namespace). Defaults fly the paper's experiments
# (Section IV): v_max 0.5 m/s, omega_max 0.5 rad/s, d_act 0.2 m, k_rep 1.
# Every key is documented in doc/surface_controller.md.
frame_id: map
odometry_timeout_s: 0.2      # no /state/odometry for this long: no setpoint, odometry failsafe
marker_rate_hz: 5.0
service_timeout_s: 2.0       # wait for the autopilot's services
estimator_status_topic: /state_estimator/status  # health: DEGRADED holds, LOST lands
estimator_status_timeout_s: 1.0  # once heard, silent this long: DEGRADED

input:                       # operator input shaping, eq. (9)
  max_speed_mps: 0.5         # v_max
  min_speed_mps: 0.05        # v_min (dead zone)
  max_yaw_rate_radps: 0.5    # omega_max
  min_yaw_rate_radps: 0.02
  max_acceleration_mps2: 0.5  # slew limit on the operator's velocity (extension; 0: the paper's step)

filter:                      # edge velocity filter, eqs. (10)-(14)
  activation_distance_m: 0.2 # d_act
  repulsion_gain: 1.0        # k_rep in (0, 1]
  braking_time_s: 0.6        # speed-aware activation (extension; 0: the paper's filter)
  keep_inward_operator_velocity: true  # eq. (13) keeps an inward push (extension; false: the paper)
  brake_on_measured_speed: true        # the fence brakes a gust's outward speed too (extension)

feedback:                    # state feedback, eq. (16), and the DJI ANGLE + THRUST mode
  kp_horizontal: 3.0         # 1/s^2 (the paper: 2; retuned with prediction/*, doc/benchmarks.md)
  kd_horizontal: 4.0         # 1/s (the paper: 2.8)
  kp_vertical: 2.0           # 1/s^2
  kd_vertical: 2.5           # 1/s
  max_tilt_deg: 35.0         # the M100's limit
  hover_thrust_percent: 64.6  # the simulated M100 (doc/m100_sim.md): identify it on a real one
  min_thrust_percent: 10.0
  max_thrust_percent: 100.0
  gravity_mps2: 9.80665
  curvature_feedforward: true

yaw:                         # orientation modes, eqs. (17)-(19)
  kp_yaw: 1.5                # 1/s
  max_yaw_rate_radps: 1.0
  feedforward_operator_rate: true
  feedforward_automatic_rate: true  # adds the automatic reference's own rate (v_theta / r)

guard:                       # operator link: never trusted
  timeout_s: 0.5
  reject_speed_mps: 5.0
  reject_yaw_rate_radps: 5.0
  max_delay_s: 0.3           # later than the link's usual delay by this: stale (0: off)
  max_future_s: 0.1          # earlier than the link's usual delay by this: from the future
  clock_step_commands: 10    # a sender's clock step is followed after this many agreeing ...
  clock_step_spread_s: 0.05  # ... refused commands whose delays agree within this ...
  clock_step_min_span_s: 0.15  # ... and whose arrivals span this (a backlog arrives at once)

disturbance:                 # disturbance observer (extension: wind, drag, imbalance)
  enabled: true
  bandwidth_radps: 2.0
  max_estimate_mps2: 2.5
  actuator_time_constant_s: 0.2  # the autopilot's attitude response (only with prediction off)
  attitude_bandwidth_radps: 15.0  # the measured-attitude observer (0: off; needs prediction on)

prediction:                  # latency compensation (extension): eq. (16) on the predicted state
  enabled: true
  localization_latency_s: 0.05   # pose stamp to the controller's step (until measured)
  measure_localization_latency: true  # median of the poses' arrival - stamp instead
  command_latency_s: 0.06        # setpoint to the autopilot acting on it (DJI: 20-100 ms)
  lookahead_s: 0.0               # further ahead with the last command held
  attitude_time_constant_s: 0.24 # second-order roll/pitch response: mean delay ...
  attitude_damping_ratio: 0.7    # ... and damping (w_n = 2 zeta / tau)
  vertical_time_constant_s: 0.05 # thrust response, first order
  identification:              # learn the two above from the measured attitude (extension)
    enabled: true
    window_s: 20.0               # exponential window of the candidates' errors
    min_excitation_mps2: 0.05    # commanded acceleration std over it before the answer is used
    min_time_s: 5.0              # commanded flight learnt before the answer is used
    min_fit: 0.5                 # share of the measured tilt's variance the answer must explain
    min_time_constant_s: 0.08    # candidate grid: time constants ...
    max_time_constant_s: 0.60
    time_constant_step_s: 0.02
    min_delay_s: 0.0             # ... and total delays (localization + command latency)
    max_delay_s: 0.30
    delay_step_s: 0.01

anticipation:                # tunnel plane transitions (extension; 0 m: the paper's switch)
  tunnel_junction_radius_m: 0.2
  lookahead_s: 0.1               # s (0.2 before the latency compensation: doc/surface_controller.md)
  tunnel_switch_hysteresis_m: 0.05  # keep the sub-plane until another is this much nearer

mission:
  approach_speed_mps: 0.3
  approach_deceleration_mps2: 0.3
  approach_lookahead_s: 0.3  # the profile's acceleration fed forward this far ahead
  capture_distance_m: 0.05
  zero_input_hold_delay_s: 0.5
  hold_capture_speed_mps: 0.1
  takeoff_timeout_s: 30.0
  landing_clearance_m: 0.5     # back away along the surface's normal before the autopilot lands
  landing_max_back_away_m: 3.0

failsafe:                    # doc/surface_controller.md, "Failsafes"
  link_lost_land_s: 30.0     # operator link lost: hold on the surface, land after this
  odometry_lost_land_s: 3.0  # no odometry: attitude-level hold by the autopilot, land after this
  battery_warn_percent: 30.0 # the operator is warned below this state of charge
  battery_land_percent: 15.0 # the MAV lands below this
