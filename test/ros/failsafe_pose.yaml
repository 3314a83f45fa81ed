# Take-off pose of test/ros/failsafe_*.test: 0.8 m in front of the plane, facing it.
initial_pose: {x: -6.0, y: -0.8, z: 0.0, yaw: 1.5708}
