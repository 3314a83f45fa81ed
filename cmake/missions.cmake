# The paper's three missions flown in simulation (closed loop on m100_sim) on the simulator's
# ground truth (the controller alone), and the cylinder and the plane on the on-board
# localization too (stereo_odometry + state_estimator, perception on). The tunnel does not fly
# on the VO yet (README.md, "Results"): `rostest surface_teleop mission_tunnel.test
# localization:=vo` runs it by hand. Needs every area: the full build. Each ground-truth
# mission flies with two seeds of the simulator's randomness (disturbances, gusts, sensor and
# localization noise): a threshold met by one lucky draw does not pass.
foreach(mission cylinder plane tunnel)
  foreach(seed 1 2)
    surface_teleop_rostest_script(mission_${mission} ARGS localization:=ground_truth seed:=${seed}
                                  DEPENDS surface_controller flight_evaluator m100_sim
                                          ground_truth_localization)
  endforeach()
endforeach()
foreach(mission cylinder plane)
  surface_teleop_rostest_script(mission_${mission} ARGS localization:=vo
                                DEPENDS surface_controller flight_evaluator m100_sim stereo_depth
                                        stereo_odometry state_estimator)
endforeach()

# VO dropouts (blacked-out camera for 1 s and 5 s) in closed loop: hold, resume, land.
surface_teleop_rostest_script(vo_dropout
                              DEPENDS surface_controller m100_sim stereo_odometry state_estimator)
