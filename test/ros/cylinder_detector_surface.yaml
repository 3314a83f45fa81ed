# The surface the controller starts with in test/ros/cylinder_detector.test: not the one the
# detector proposes, so that a Reject leaving it and an Accept replacing it both show.
surface:
  type: cylinder
  point: [3.0, 3.0, 1.0]
  radius: 2.0
  height: 3.0
