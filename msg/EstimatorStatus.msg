# State of state_estimator, published at status_rate_hz.

uint8 HEALTH_OK = 0        # fused with visual odometry
uint8 HEALTH_DEGRADED = 1  # dead reckoning on IMU and height: the controller stops tele-operation
uint8 HEALTH_LOST = 2      # no usable VO for longer than lost_timeout_s: the controller lands

Header header
uint8 health
string health_name
string reason                      # why DEGRADED / LOST; empty when OK
float32 vo_age_s                   # time since the last accepted VO update (sim/ROS time)
uint32 vo_updates_accepted
uint32 vo_updates_rejected         # chi-square gate or too old for the buffer
uint32 height_updates_accepted
uint32 height_updates_rejected
geometry_msgs/Vector3 position_std_m  # square roots of the position covariance diagonal
float32 velocity_std_mps           # largest velocity standard deviation
uint32 vo_resets                   # pose reset to the VO's after a run of rejected VO poses
uint32 vo_reanchor_requests        # VO asked to re-anchor on the estimate (~vo_reanchor)
uint32 vo_fused_without_height     # VO poses refused whole, fused without their z (height sensors hold it)
uint32 zero_velocity_resets        # on the ground, zero velocity refused in a row: velocity reset to 0
uint32 position_fixes_accepted     # position fixes against the structure (~position_fix_topic)
uint32 position_fixes_rejected     # chi-square gate or too old for the buffer
geometry_msgs/Vector3 vo_drift_m   # the VO's estimated drift: its position minus the estimate's
