# The paper's three missions flown in simulation (closed loop on m100_sim) on the simulator's
# ground truth (the controller alone), and the cylinder on the on-board localization too
# (stereo_odometry + state_estimator, perception on). The plane and the tunnel do not fly on the
# VO yet (README.md, "Results"): `rostest surface_teleop mission_plane.test localization:=vo`
# runs them by hand. Needs every area: the full build. Each ground-truth mission flies with two
# seeds of the simulator's randomness (disturbances, gusts, sensor and localization noise): a
# threshold met by one lucky draw does not pass.
foreach(mission cylinder plane tunnel)
  foreach(seed 1 2)
    surface_teleop_rostest_script(mission_${mission} ARGS localization:=ground_truth seed:=${seed}
                                  DEPENDS surface_controller flight_evaluator m100_sim
                                          ground_truth_localization)
  endforeach()
endforeach()
surface_teleop_rostest_script(mission_cylinder ARGS localization:=vo
                              DEPENDS surface_controller flight_evaluator m100_sim stereo_depth
                                      stereo_odometry state_estimator)

# VO dropouts (blacked-out camera for 1 s and 5 s) in closed loop: hold, resume, land.
surface_teleop_rostest_script(vo_dropout
                              DEPENDS surface_controller m100_sim stereo_odometry state_estimator)
