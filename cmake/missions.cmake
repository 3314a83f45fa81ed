# The paper's three missions flown in simulation (closed loop on m100_sim) on the simulator's
# ground truth (the controller alone), and the cylinder on the on-board localization too
# (stereo_odometry + state_estimator, perception on). The plane and the tunnel do not fly on the
# VO yet (README.md, "Results"): `rostest surface_teleop mission_plane.test localization:=vo`
# runs them by hand. Needs every area: the full build.
foreach(mission cylinder plane tunnel)
  surface_teleop_rostest_script(mission_${mission} ARGS localization:=ground_truth
                                DEPENDS surface_controller flight_evaluator m100_sim
                                        ground_truth_localization)
endforeach()
surface_teleop_rostest_script(mission_cylinder ARGS localization:=vo
                              DEPENDS surface_controller flight_evaluator m100_sim stereo_depth
                                      stereo_odometry state_estimator)

# VO dropouts (blacked-out camera for 1 s and 5 s) in closed loop: hold, resume, land.
surface_teleop_rostest_script(vo_dropout
                              DEPENDS surface_controller m100_sim stereo_odometry state_estimator)
