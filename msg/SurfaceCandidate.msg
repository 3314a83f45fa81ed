# What the cylinder_detector proposes (issue 9): the structure it fitted before take-off, how
# well it fits, and the stand-off its ~accept would use. Nothing changes the controller's surface
# until the operator accepts (cylinder_detector ~accept).

uint8 TYPE_NONE = 0      # nothing found (status says why) or nothing detected yet
uint8 TYPE_CYLINDER = 1  # a pillar: the virtual cylinder around its axis
uint8 TYPE_PLANE = 2     # a facade: the virtual plane in front of it

uint8 SHAPE_NONE = 0
uint8 SHAPE_ROUND = 1
uint8 SHAPE_SQUARE = 2

Header header                # frame map; stamp of the newest cloud detected on
uint32 id                    # new for every detection (0: none yet); ~accept names it
uint8 type
string status                # for the operator: what was found, or why nothing was
bool good_fit                # inlier_share and rms_residual within the detector's limits:
                             # ~accept refuses a candidate without it

# Fit quality
uint32 points                # points of the structure's cluster
float64 inlier_share         # share of them within the inlier distance of the model
float64 rms_residual         # RMS distance of the inliers to the model (m)

# TYPE_CYLINDER: the pillar
uint8 shape
geometry_msgs/Point axis_point  # on its vertical axis, at the floor (m, map)
float64 radius               # round: radius; square: circumscribed radius (m)
float64 side                 # square: side of the section; round: diameter (m)
float64 yaw                  # square: direction of a face's normal (rad, ENU)
float64 height               # seen height above the floor, a lower bound (m)

# TYPE_PLANE: the facade
geometry_msgs/Point centre   # middle of the fitted points' extent (m, map)
geometry_msgs/Vector3 normal # horizontal, from the facade towards the MAV
geometry_msgs/Vector3 u1     # horizontal along the facade, u1 x z = normal
float64 width                # extent of the fitted points along u1 (m)
float64 plane_height         # extent along z (m)

# The surface ~accept would set with the default stand-off (SetSurface's fields, map)
float64 default_standoff             # m between the structure and the virtual surface
geometry_msgs/Point surface_point    # cylinder: axis point at its bottom; plane: centre P
float64 surface_radius               # cylinder r
float64 surface_height               # cylinder h
geometry_msgs/Vector3 surface_u1     # plane u1 (horizontal), u2 (up), widths w1, w2
geometry_msgs/Vector3 surface_u2
float64 surface_width1
float64 surface_width2
