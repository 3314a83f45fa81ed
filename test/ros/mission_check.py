#!/usr/bin/python3
"""rostest checker of a simulated mission (test/ros/mission_*.test).

Waits for the scripted operator to finish its segments, computes the paper's indicators from
ground truth (scripts/flight_report.py), writes the report next to the run, and fails when the
flight is worse than the thresholds given as private parameters.
"""
import collections
import json
import os
import sys
import time
import unittest

import rospkg
import rospy
import rostest
from rosgraph_msgs.msg import Log

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("surface_teleop"), "scripts"))
import flight_report  # noqa: E402


# The nodes' warnings and errors, from /rosout (under rostest nothing publishes /rosout_agg and
# no rosout.log is written): the last ones go with a failure's message and all of them, up to a
# bound, into node_warnings.log.
NODE_WARNINGS = collections.deque(maxlen=500)
LEVELS = {Log.WARN: "WARN", Log.ERROR: "ERROR", Log.FATAL: "FATAL"}


def keep_warning(msg):
    if msg.level in LEVELS:
        NODE_WARNINGS.append("%.3f %s %s: %s" % (msg.header.stamp.to_sec(), LEVELS[msg.level],
                                                 msg.name, msg.msg))


class MissionCheck(unittest.TestCase):
    def setUp(self):
        self.output_dir = rospy.get_param("~output_dir")
        self.timeout_s = rospy.get_param("~timeout_s", 900.0)

    def tearDown(self):
        if os.path.isdir(self.output_dir):
            with open(os.path.join(self.output_dir, "node_warnings.log"), "w") as f:
                f.writelines(line + "\n" for line in list(NODE_WARNINGS))

    def last_warnings(self, count=8):
        lines = list(NODE_WARNINGS)[-count:]
        return ("; the nodes' last warnings:\n  " + "\n  ".join(lines)) if lines else ""

    def wait_for_phase(self, wanted):
        path = os.path.join(self.output_dir, "timeline.json")
        start = time.time()
        end = start + self.timeout_s
        while time.time() < end and not rospy.is_shutdown():
            # A timeline older than this test is a previous run's: not this flight.
            fresh = os.path.exists(path) and os.path.getmtime(path) >= start - 1.0
            if not fresh and time.time() - start > 120.0:
                self.fail("the scripted operator wrote no timeline within 120 s: it did not start "
                          "(see its output above)")
            if fresh:
                try:
                    with open(path) as f:
                        phases = [p["name"] for p in json.load(f).get("phases", [])]
                except ValueError:
                    phases = []  # being written
                failed = [p for p in phases if p.startswith("failed")]
                if failed:
                    time.sleep(1.0)  # the warnings logged with the failure arrive
                self.assertFalse(failed, "the scripted operator failed: %s%s"
                                 % (failed, self.last_warnings()))
                if wanted in phases:
                    return
            time.sleep(1.0)
        self.fail("the mission did not reach '%s' within %.0f s (wall)%s"
                  % (wanted, self.timeout_s, self.last_warnings()))

    def test_mission_meets_the_targets(self):
        self.wait_for_phase("done")
        time.sleep(1.0)  # the last samples reach the recorder
        metrics = flight_report.compute_metrics(self.output_dir)
        with open(os.path.join(self.output_dir, "metrics.json"), "w") as f:
            json.dump(flight_report.public(metrics), f, indent=2)
        title = "%s (rostest)" % metrics["scenario"]
        flight_report.plot(self.output_dir, metrics, title)
        with open(os.path.join(self.output_dir, "summary.md"), "w") as f:
            f.write(flight_report.summary_markdown(metrics, title))
        d = metrics["distance"]
        moving = metrics["distance_teleop_input"]
        rospy.loginfo("%s: %.1f %% < 5 cm, %.1f %% < 10 cm, max %.1f cm over %.0f s; while moved by "
                      "the operator (%.0f s) %.1f %% / %.1f %%", metrics["scenario"], 100 * d["under_5cm"],
                      100 * d["under_10cm"], 100 * d["max_m"], metrics["mission_time_s"], moving["time_s"],
                      100 * moving["under_5cm"], 100 * moving["under_10cm"])
        # The sim's clock ran at the pace asked: a machine that could not keep it flew another
        # test than the one configured (and its wall-time budget is wrong).
        if rospy.has_param("~real_time_factor"):
            asked = float(rospy.get_param("~real_time_factor"))
            loop = metrics["loop"]
            rospy.loginfo("%s: real-time factor %.2f achieved (%.2f asked), controller status age "
                          "p99 %.0f ms", metrics["scenario"], loop["real_time_factor_achieved"], asked,
                          1000 * loop["status_age_p99_s"])
            self.assertGreaterEqual(loop["real_time_factor_achieved"],
                                    rospy.get_param("~min_real_time_share", 0.9) * asked,
                                    "the simulation could not keep the real-time factor asked")
            # 10-18 ms on an idle machine; 150-220 ms while four builds shared the 2 cores, with
            # the mission's figures unchanged: the bound catches a starved loop, not a busy one.
            self.assertLessEqual(loop["status_age_p99_s"], rospy.get_param("~max_status_age_s", 0.25),
                                 "the controller's status lagged the simulated clock: it could not "
                                 "keep up at this real-time factor")
        self.assertGreaterEqual(metrics["mission_time_s"], rospy.get_param("~min_mission_time_s", 120.0))
        # The operator's inputs were flown: tele-operation most of the time, velocities tracked.
        self.assertGreaterEqual(metrics["teleop_time_share"], rospy.get_param("~min_teleop_share", 0.7),
                                "the MAV was not tele-operated for most of the mission")
        v = metrics["velocity_tracking"]
        self.assertLessEqual(v["horizontal_rms_mps"], rospy.get_param("~max_velocity_rms_mps", 0.2))
        self.assertLessEqual(v["vertical_rms_mps"], rospy.get_param("~max_velocity_rms_mps", 0.2))
        self.assertGreaterEqual(d["under_5cm"], rospy.get_param("~min_under_5cm"),
                                "time under 5 cm below the threshold")
        self.assertGreaterEqual(d["under_10cm"], rospy.get_param("~min_under_10cm"),
                                "time under 10 cm below the threshold")
        # Holds and spins in place are easy samples: the same targets while the MAV is moved.
        self.assertGreater(moving["time_s"], 0.5 * metrics["mission_time_s"],
                           "the operator moved the MAV for less than half the mission")
        if rospy.has_param("~min_under_5cm_moving"):
            self.assertGreaterEqual(moving["under_5cm"], rospy.get_param("~min_under_5cm_moving"),
                                    "time under 5 cm while the operator moves the MAV below the threshold")
            self.assertGreaterEqual(moving["under_10cm"], rospy.get_param("~min_under_10cm_moving"),
                                    "time under 10 cm while the operator moves the MAV below the threshold")
        self.assertLessEqual(d["max_m"], rospy.get_param("~max_distance_m"),
                             "the MAV went further from the surface than allowed")
        self.assertLessEqual(d["max_outside_bounds_m"], rospy.get_param("~max_outside_bounds_m", 0.10),
                             "the MAV left the surface's bounds")
        # The simulator has no collisions: the evaluator checks the true trajectory against the
        # scene (every shipped surface keeps 0.45 m from it, an M100's rotor tips reach 0.5 m).
        self.assertIn("clearance", metrics, "no clearance to the scene: %s" %
                      metrics.get("clearance_error", "no ground-truth trajectory"))
        c = metrics["clearance"]
        rospy.loginfo("%s: least clearance to the scene %.2f m (%s at %.1f s)", metrics["scenario"],
                      c["min_m"], c["object"], c["t_s"])
        self.assertGreaterEqual(c["min_m"], rospy.get_param("~min_clearance_m", 0.25),
                                "the MAV came closer to the structure than min_clearance_m (%s at "
                                "%.1f s)" % (c["object"], c["t_s"]))
        if rospy.has_param("~min_estimate_under_5cm"):
            # The control loop on its own: the surface it flies, from the estimate it flies on.
            self.assertGreaterEqual(metrics["distance_from_estimate"]["under_5cm"],
                                    rospy.get_param("~min_estimate_under_5cm"),
                                    "the controller held its surface less well (from its estimate)")
        if rospy.has_param("~max_transition_overshoot_m"):
            self.assertIn("transitions", metrics)
            self.assertGreater(metrics["transitions"]["count"], 0, "no plane transition was flown")
            if rospy.has_param("~transitions"):
                self.assertEqual(metrics["transitions"]["count"], rospy.get_param("~transitions"),
                                 "plane crossings counted differ from the scenario's")
            self.assertLessEqual(metrics["transitions"]["max_overshoot_m"],
                                 rospy.get_param("~max_transition_overshoot_m"))
        if rospy.has_param("~max_estimator_position_rms_m"):
            self.assertIn("localization", metrics, "no VO trajectory was recorded")
            loc = metrics["localization"]
            rospy.loginfo("%s: VO ATE %.1f cm, end drift %s %%, estimator %.1f cm / %.3f m/s RMS",
                          metrics["scenario"], 100 * loc["vo"]["ate_rmse_m"],
                          loc["vo"]["end_drift_percent"], 100 * loc["estimate"]["position_rms_m"],
                          loc["estimate"]["velocity_rms_mps"])
            self.assertLessEqual(loc["estimate"]["position_rms_m"],
                                 rospy.get_param("~max_estimator_position_rms_m"),
                                 "the estimator's position error is too large")
            self.assertLessEqual(loc["estimate"]["velocity_rms_mps"],
                                 rospy.get_param("~max_estimator_velocity_rms_mps"),
                                 "the estimator's velocity error is too large")
            self.assertLessEqual(loc["vo"]["ate_rmse_m"], rospy.get_param("~max_vo_ate_rmse_m"),
                                 "the visual odometry drifted too far")
        if rospy.has_param("~max_detection_axis_error_m"):
            self.check_ground_start(metrics)
        if rospy.has_param("~min_fence_activations"):
            self.assertGreaterEqual(metrics["fence_activations"],
                                    rospy.get_param("~min_fence_activations"))

    def check_ground_start(self, metrics):
        """The mission from the ground: the accepted detection and the map the mapper saved (the
        flight's indicators above are against the true pillar's surface)."""
        self.assertIn("detection", metrics, "no detection was accepted before take-off")
        det = metrics["detection"]
        accepted = metrics["distance_to_accepted_surface"]
        rospy.loginfo("%s: detection axis error %.1f cm, radius error %+.1f cm, floor %+.1f cm, "
                      "candidate %.2f s after the first cloud; to the accepted surface %.1f %% "
                      "< 5 cm, max %.1f cm", metrics["scenario"], 100 * det["axis_error_m"],
                      100 * det["radius_error_m"], 100 * det["floor_error_m"],
                      det.get("time_to_candidate_s", float("nan")), 100 * accepted["under_5cm"],
                      100 * accepted["max_m"])
        self.assertLessEqual(det["axis_error_m"], rospy.get_param("~max_detection_axis_error_m"),
                             "the accepted pillar's axis is too far from the true one")
        self.assertLessEqual(abs(det["radius_error_m"]), rospy.get_param("~max_detection_radius_error_m"),
                             "the accepted pillar's radius is off")
        self.assertIn("time_to_candidate_s", det, "the operator saw no stereo cloud")
        self.assertLessEqual(det["time_to_candidate_s"], rospy.get_param("~max_time_to_candidate_s"),
                             "the candidate came too late after the first cloud (sim time)")
        self.assertIn("map", metrics, "no map was saved or evaluated")
        m = metrics["map"]
        rospy.loginfo("%s: map vertex RMS %.2f cm (%d vertices), pillar coverage %.1f %% of %d",
                      metrics["scenario"], 100 * m["rms_m"], m["vertices"], 100 * m["coverage_5cm"],
                      m["seen_samples"])
        self.assertLessEqual(m["rms_m"], rospy.get_param("~max_map_rms_m"),
                             "the mesh is too far from the true scene")
        self.assertGreaterEqual(m["coverage_5cm"], rospy.get_param("~min_map_coverage"),
                                "the mesh misses too much of the pillar the camera saw")


if __name__ == "__main__":
    rospy.init_node("mission_check")
    rospy.Subscriber("/rosout", Log, keep_warning, queue_size=1000)
    rostest.rosrun("surface_teleop", "mission_check", MissionCheck, sys.argv)
