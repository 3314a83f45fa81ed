# Scripted operator for test/ros/vo_dropout.test: around the pillar at full speed long enough for
# the checker to black the camera out twice (1 s, then 5 s); no landing of its own (the 5 s
# dropout lands the MAV).
initial_pose: {x: -7.0, y: 0.0, z: 0.0, yaw: 0.0}
scenario:
  name: cylinder
  mapping: vertical_surface
  orientation_mode: automatic
  settle_s: 2.0
  land: false
  segments:
    - {label: around, duration_s: 90.0, v2: 0.5}
