# One operator command from the ground station (published at 50 Hz).
# The controller re-applies saturation and dead zone (paper eq. 9): the link is never trusted.

uint8 ORIENTATION_ABSOLUTE = 0   # yaw reference initialised at the current yaw (eq. 17-19)
uint8 ORIENTATION_AUTOMATIC = 1  # yaw reference given by the surface (towards the axis, ...)

uint8 MAPPING_VERTICAL_SURFACE = 0  # sticks for a cylinder or a vertical plane (paper Fig. 6 left)
uint8 MAPPING_TUNNEL = 1            # sticks for the tunnel (paper Fig. 6 right)

Header header
uint32 sequence        # increases by one per command; 0 after a restart of the sender
float64 v_tangential_2 # m/s along e2 (cylinder: e_theta, plane: u1, tunnel: u_axis)
float64 v_tangential_3 # m/s along e3 (cylinder: e_h, plane: u2, tunnel: around the section)
float64 yaw_rate       # rad/s, positive counter-clockwise seen from above
uint8 orientation_mode
uint8 stick_mapping
bool enable            # dead-man: false asks the MAV to hold on the surface

# Authentication (doc/command_link.md): HMAC-SHA256 under the pre-shared key `key_id` over
# the fields above and `counter`, which increases with every command of that key (it survives
# a restart of the sender). key_id 0 and an empty tag: not authenticated (auth off).
uint32 key_id
uint64 counter
uint8[] tag
