# A surface that is not shipped in config/surfaces/, for test/ros/vo_dropout.test: the warehouse
# pillar inspected on a 3.5 m radius (the shipped cylinder has 4.5 m), 5 m high, 1 m up.
surface:
  type: cylinder
  point: [0.0, 0.0, 1.0]
  radius: 3.5
  height: 5.0
