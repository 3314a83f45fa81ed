#!/usr/bin/python3
"""rostest checker of test/ros/vo_dropout.test: what a VO dropout does to a flying MAV.

Waits for the MAV to be tele-operated around the pillar on VO + estimator, then blacks the
stereo camera out (/sim/camera_blackout) for 1 s and later for 5 s, and checks from ground
truth:
- 1 s: the controller holds within 1 s of the dropout (tele-operation suspended while the
  estimator is DEGRADED), the dropout takes the MAV no more than 10 cm further from the virtual
  cylinder than it was when the camera went black, and tele-operation resumes once the VO is
  back;
- 5 s: the controller holds, then lands once the estimator declares the localization LOST
  (after lost_timeout_s, not before), and the MAV is on the ground in the end; until the
  landing starts the dead reckoning keeps it within 20 cm of the surface.
The MAV flies on the VO before the dropouts, so it starts them off the surface by the VO's own
error (a few cm): the 1 s criterion counts what the dropout adds to it.
The distance to the cylinder is computed here from the surface's parameters, not by the
controller's code.
"""
import math
import sys
import threading
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64
from surface_teleop.msg import ControllerStatus, EstimatorStatus, VoStatus


class Cylinder:
    def __init__(self, point, radius, height):
        self.point, self.radius, self.height = point, radius, height

    def distance(self, p):
        """Distance from p to the bounded cylinder's lateral surface."""
        dx, dy = p[0] - self.point[0], p[1] - self.point[1]
        radial = math.hypot(dx, dy) - self.radius
        dz = p[2] - self.point[2]
        axial = max(0.0, -dz, dz - self.height)
        return math.hypot(radial, axial)


class VoDropoutCheck(unittest.TestCase):
    def setUp(self):
        s = rospy.get_param("~surface")
        self.assertEqual(s["type"], "cylinder")
        self.surface = Cylinder(s["point"], s["radius"], s["height"])
        self.lost_timeout_s = rospy.get_param("~lost_timeout_s")
        self.lock = threading.Lock()
        self.status = None
        self.health = None
        self.vo_state = None
        self.distance = None
        self.position = None
        self.worst = 0.0  # max distance since the last reset_worst()
        self.blackout_pub = rospy.Publisher("/sim/camera_blackout", Float64, queue_size=1, latch=False)
        rospy.Subscriber("/surface_controller/status", ControllerStatus, self.on_status)
        rospy.Subscriber("/state_estimator/status", EstimatorStatus, self.on_health)
        rospy.Subscriber("/stereo_odometry/status", VoStatus, self.on_vo)
        rospy.Subscriber("/sim/ground_truth/odometry", Odometry, self.on_truth)

    def on_status(self, msg):
        with self.lock:
            self.status = msg

    def on_health(self, msg):
        with self.lock:
            self.health = msg

    def on_vo(self, msg):
        with self.lock:
            self.vo_state = msg.state

    def on_truth(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.position = (p.x, p.y, p.z)
            self.distance = self.surface.distance(self.position)
            self.worst = max(self.worst, self.distance)

    def reset_worst(self):
        with self.lock:
            self.worst = self.distance or 0.0

    def state(self):
        with self.lock:
            return self.status.state if self.status else None

    def wait_for(self, predicate, timeout_s, what):
        """Waits in sim time; returns the sim time it took."""
        start = rospy.get_time()
        rate = rospy.Rate(50)
        while not rospy.is_shutdown():
            with self.lock:
                ok = predicate()
            if ok:
                return rospy.get_time() - start
            if rospy.get_time() - start > timeout_s:
                with self.lock:
                    state = self.status.state_name if self.status else "no status"
                    health = self.health.health_name if self.health else "no estimator status"
                self.fail("timed out after %.0f s (sim) waiting for %s (controller %s, estimator %s)"
                          % (timeout_s, what, state, health))
            rate.sleep()
        self.fail("shut down while waiting for %s" % what)

    def blackout(self, duration_s):
        rospy.loginfo("vo_dropout: camera black for %.1f s", duration_s)
        self.blackout_pub.publish(Float64(duration_s))

    def test_dropouts(self):
        self.wait_for(lambda: self.status is not None and self.status.state == ControllerStatus.STATE_TELEOP,
                      240.0, "tele-operation on the surface")
        rospy.sleep(5.0)  # in sim time: well into the circle
        self.assertEqual(self.state(), ControllerStatus.STATE_TELEOP)
        while self.blackout_pub.get_num_connections() == 0 and not rospy.is_shutdown():
            rospy.sleep(0.1)

        # 1 s: hold, stay on the surface, resume.
        self.reset_worst()
        with self.lock:
            before_1s = self.distance
        self.blackout(1.0)
        hold_after = self.wait_for(lambda: self.status.state == ControllerStatus.STATE_HOLD, 2.0,
                                   "the hold after a 1 s dropout")
        self.assertLess(hold_after, 1.0, "tele-operation was not suspended within 1 s of the dropout")
        resumed_after = self.wait_for(lambda: self.status.state == ControllerStatus.STATE_TELEOP, 15.0,
                                      "tele-operation to resume after the 1 s dropout")
        rospy.loginfo("vo_dropout: 1 s dropout: hold after %.2f s, tele-operation again %.2f s later",
                      hold_after, resumed_after)
        rospy.sleep(5.0)
        with self.lock:
            worst_1s = self.worst
        rospy.loginfo("vo_dropout: 1 s dropout: %.1f cm from the surface when the camera went black, "
                      "at most %.1f cm in the next 6 s", 100 * before_1s, 100 * worst_1s)
        self.assertLessEqual(worst_1s - before_1s, 0.10, "a 1 s VO dropout took the MAV off its surface")
        self.assertEqual(self.state(), ControllerStatus.STATE_TELEOP)

        # 5 s: hold, then land after lost_timeout_s.
        self.reset_worst()
        with self.lock:
            start_xy = self.position[:2]
        self.blackout(5.0)
        t0 = rospy.get_time()
        self.wait_for(lambda: self.status.state == ControllerStatus.STATE_HOLD, 2.0,
                      "the hold after the 5 s dropout started")
        self.wait_for(lambda: self.status.state == ControllerStatus.STATE_LANDING,
                      self.lost_timeout_s + 3.0, "the landing on a lost localization")
        with self.lock:
            worst_5s = self.worst
            drift = math.hypot(self.position[0] - start_xy[0], self.position[1] - start_xy[1])
            health = self.health.health if self.health else None
        landing_after = rospy.get_time() - t0
        rospy.loginfo("vo_dropout: 5 s dropout: landing %.2f s after it began, %.1f cm from the surface "
                      "at most until then, %.1f cm horizontal drift", landing_after, 100 * worst_5s,
                      100 * drift)
        self.assertGreaterEqual(landing_after, self.lost_timeout_s - 0.5, "landed before lost_timeout_s")
        self.assertEqual(health, EstimatorStatus.HEALTH_LOST)
        self.assertLessEqual(worst_5s, 0.20, "the MAV left its surface while holding on dead reckoning")
        self.wait_for(lambda: self.status.state == ControllerStatus.STATE_IDLE, 60.0, "the MAV on the ground")


if __name__ == "__main__":
    rospy.init_node("vo_dropout_check")
    rostest.rosrun("surface_teleop", "vo_dropout_check", VoDropoutCheck, sys.argv)
