# State of the surface-constrained controller, published at the odometry rate.

uint8 STATE_IDLE = 0        # on the ground, no setpoints sent
uint8 STATE_TAKING_OFF = 1  # autopilot take-off task running
uint8 STATE_HOLD = 2        # in the air, holding a fixed point (on or off the surface)
uint8 STATE_APPROACH = 3    # flying onto the surface at bounded speed
uint8 STATE_TELEOP = 4      # on-surface tele-operation (paper Section II)
uint8 STATE_LANDING = 5     # landing: backing away from the surface, then the autopilot's task
                            # (landing_phase)

uint8 LANDING_NONE = 0       # not landing
uint8 LANDING_BACK_AWAY = 1  # flying away from the surface along its normal (setpoints sent)
uint8 LANDING_HANDOVER = 2   # waiting for the autopilot to accept its landing task
uint8 LANDING_AUTOPILOT = 3  # the autopilot's landing task runs (no setpoint)

uint8 FAILSAFE_NONE = 0  # doc/surface_controller.md, "Failsafes"
uint8 FAILSAFE_WARN = 1  # the operator is warned (battery below failsafe/battery_warn_percent)
uint8 FAILSAFE_HOLD = 2  # tele-operation stopped: link lost (on the surface), no odometry
                         # (attitude-level on the autopilot), localization DEGRADED
uint8 FAILSAFE_LAND = 3  # a failsafe landed the MAV (kept until it is on the ground)

uint8 SURFACE_NONE = 0
uint8 SURFACE_CYLINDER = 1
uint8 SURFACE_PLANE = 2
uint8 SURFACE_TUNNEL = 3

Header header
uint8 state
string state_name
bool on_surface              # hold point / reference is on the virtual surface
uint8 surface_type
int8 active_subplane         # tunnel: 0 right side, 1 top, 2 left side; -1 otherwise
geometry_msgs/Point xi_des   # reference position in map (m)
geometry_msgs/Vector3 v_des  # reference velocity in map (m/s)
float64 v_filtered_2         # filtered tangential velocity along e2 (m/s), eq. (11)
float64 v_filtered_3         # filtered tangential velocity along e3 (m/s)
float64 v_operator_2         # operator velocity after eq. (9) (m/s)
float64 v_operator_3
string[] active_edges        # names of the outer edges whose filter acts, eq. (13)
float64 distance_to_surface  # estimated distance to the bounded surface (m)
geometry_msgs/Vector3 disturbance  # disturbance observer's estimate (m/s^2, map)
float64 yaw_des              # yaw reference (rad, ENU)
float64 roll_cmd             # command sent: roll (rad, FLU)
float64 pitch_cmd            # command sent: pitch (rad, FLU)
float64 thrust_cmd_percent   # command sent: thrust (0-100 %)
float64 yaw_rate_cmd         # command sent: yaw rate (rad/s)
bool setpoint_sent           # false while the autopilot flies a task (take-off, landing)
uint32 commands_rejected     # operator commands refused since start, for any reason below or
                             # NaN, out of range, out of order
bool link_authenticated      # auth/enabled: only authenticated commands and actions are taken
uint32 commands_refused_unknown_key  # by reason (doc/command_link.md)
uint32 commands_refused_bad_tag      # forged or tampered, or not authenticated at all
uint32 commands_refused_replay       # counter not above the last one: replayed or reordered
uint32 commands_refused_stale        # later than the link's usual delay by guard/max_delay_s
uint32 commands_refused_future       # earlier than it by guard/max_future_s
uint32 actions_accepted              # authenticated mission actions carried out
uint32 actions_refused               # mission actions refused by the authentication
bool teleop_link_ok          # a valid operator command arrived within the timeout
bool odometry_ok             # /state/odometry arrived within odometry_timeout_s
uint8 localization_health    # state estimator's health (EstimatorStatus HEALTH_*: 0 OK, 1 DEGRADED,
                             # 2 LOST); OK when no estimator reports (ground-truth localization)
string localization_reason   # why it is not OK
uint8 landing_phase          # LANDING_*
uint8 failsafe               # FAILSAFE_*: the most severe failsafe action in force
string failsafe_name
string failsafe_reason       # every active trigger and its action ("" when none)
bool failsafe_link_lost      # no valid command within guard/timeout_s, or the ground station's link lost
bool failsafe_odometry_lost  # no odometry, or the localization DEGRADED or LOST
bool failsafe_battery_low    # below failsafe/battery_warn_percent
bool failsafe_battery_critical  # below failsafe/battery_land_percent
float64 failsafe_land_in_s   # time left before a pending failsafe landing (s); -1: none pending
float64 battery_percent      # state of charge (0-100 %); NaN: no /dji_sdk/battery_state heard
bool response_identified     # the autopilot's response is identified (prediction/identification)
float64 attitude_time_constant  # roll/pitch response time constant in use (s): identified or configured
float64 command_latency      # command latency in use (s): identified or configured
float64 localization_latency # localization latency in use (s): measured or configured
