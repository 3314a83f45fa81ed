# The controller's failsafes in closed loop on m100_sim and ground-truth localization
# (issue 11 part 2): operator link lost, odometry lost, battery low. About 1 min each.
foreach(trigger link odometry battery)
  surface_teleop_rostest_script(failsafe_${trigger}
                                DEPENDS surface_controller m100_sim ground_truth_localization)
endforeach()
