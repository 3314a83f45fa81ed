#!/usr/bin/python3
"""rostest checker of test/ros/failsafe_*.test: the controller's failsafes in closed loop.

The checker is the operator: it takes off, flies onto the plane, tele-operates along it, and
then makes one failsafe trigger (~trigger):
- link: its commands stop for 2 s (the controller holds on the surface, FAILSAFE_HOLD, the
  reason in ~status) and resume (tele-operation again); then they stop for good: the MAV holds
  on the surface and lands failsafe/link_lost_land_s later, backing away first;
- odometry: /state/odometry stops for 1 s (tele-operation stopped, never more than 10 cm off
  the surface, then flown again), then for 10 s: the MAV lands after
  failsafe/odometry_lost_land_s instead of drifting with the operator's command;
- battery: the simulated battery starts low and drains fast: the operator is warned below
  failsafe/battery_warn_percent, the MAV lands below failsafe/battery_land_percent.
It ends on the ground, in front of the plane by at least ~min_landing_clearance_m (or, for the
blind odometry landing, before the odometry is back and not more than ~max_drift_towards_m
closer to the plane than where the odometry was lost).
Distances to the plane are computed here from the surface's parameters and ground truth.
"""
import math
import os
import sys
import threading
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64
from std_srvs.srv import Trigger
from surface_teleop.msg import ControllerStatus, TeleopCommand
from surface_teleop.srv import AuthenticatedAction, AuthenticatedActionRequest

import rospkg
sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("surface_teleop"), "scripts"))
from command_auth import signer_from_params  # noqa: E402

ACTIONS = {"takeoff": AuthenticatedActionRequest.TAKEOFF,
           "engage": AuthenticatedActionRequest.ENGAGE,
           "land": AuthenticatedActionRequest.LAND}


class Plane:
    def __init__(self, s):
        self.point, self.u1, self.u2 = s["point"], s["u1"], s["u2"]
        self.w1, self.w2 = s["width1"], s["width2"]
        u1, u2 = self.u1, self.u2
        self.normal = (u1[1] * u2[2] - u1[2] * u2[1], u1[2] * u2[0] - u1[0] * u2[2],
                       u1[0] * u2[1] - u1[1] * u2[0])

    def in_front(self, p):
        """Signed distance to the infinite plane, positive on the MAV's side."""
        return sum(n * (a - b) for n, a, b in zip(self.normal, p, self.point))

    def distance(self, p):
        """Distance to the bounded plane."""
        d = [a - b for a, b in zip(p, self.point)]
        a1 = sum(x * y for x, y in zip(d, self.u1))
        a2 = sum(x * y for x, y in zip(d, self.u2))
        e1 = max(0.0, abs(a1) - self.w1 / 2)
        e2 = max(0.0, abs(a2) - self.w2 / 2)
        return math.sqrt(self.in_front(p) ** 2 + e1 ** 2 + e2 ** 2)


class FailsafeCheck(unittest.TestCase):
    def setUp(self):
        self.trigger = rospy.get_param("~trigger")
        self.plane = Plane(rospy.get_param("~surface"))
        self.clearance_m = rospy.get_param("~landing_clearance_m", 0.5)
        self.signer = signer_from_params(rospy.get_param)
        self.lock = threading.Lock()
        self.status = None
        self.position = None
        self.worst = 0.0  # max distance to the plane since reset_worst()
        self.states = []  # (sim time, status) of every failsafe or state change
        self.sending = False
        self.v2 = 0.0
        self.sequence = 0
        self.command_pub = rospy.Publisher("/teleop/command", TeleopCommand, queue_size=10)
        self.blackout_pub = rospy.Publisher("/sim/odometry_blackout", Float64, queue_size=1)
        rospy.Subscriber("/surface_controller/status", ControllerStatus, self.on_status)
        rospy.Subscriber("/sim/ground_truth/odometry", Odometry, self.on_truth)
        threading.Thread(target=self.operator, daemon=True).start()

    # --- the operator ----------------------------------------------------------------------
    def operator(self):
        rate = rospy.Rate(50)
        while not rospy.is_shutdown():
            with self.lock:
                sending, v2 = self.sending, self.v2
            if sending:
                msg = TeleopCommand()
                msg.header.stamp = rospy.Time.now()
                self.sequence += 1
                msg.sequence = self.sequence
                msg.v_tangential_2 = v2
                msg.orientation_mode = TeleopCommand.ORIENTATION_AUTOMATIC
                msg.enable = True
                if self.signer:
                    self.signer.sign_command(msg)
                self.command_pub.publish(msg)
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return

    def send(self, on, v2=0.0):
        with self.lock:
            self.sending, self.v2 = on, v2

    def action(self, name):
        if self.signer:
            service = "/surface_controller/authenticated_action"
            rospy.wait_for_service(service, timeout=30.0)
            req = AuthenticatedActionRequest(action=ACTIONS[name], stamp=rospy.Time.now())
            answer = rospy.ServiceProxy(service, AuthenticatedAction)(self.signer.sign_action(req))
        else:
            rospy.wait_for_service("/surface_controller/" + name, timeout=30.0)
            answer = rospy.ServiceProxy("/surface_controller/" + name, Trigger)()
        self.assertTrue(answer.success, "%s refused: %s" % (name, answer.message))

    # --- what is observed ------------------------------------------------------------------
    def on_status(self, msg):
        with self.lock:
            previous = self.status
            self.status = msg
            if previous is None or (previous.state, previous.failsafe, previous.landing_phase) != \
                    (msg.state, msg.failsafe, msg.landing_phase):
                self.states.append((rospy.get_time(), msg))
                rospy.loginfo("failsafe_check: %s, landing phase %d, failsafe %s: %s", msg.state_name,
                              msg.landing_phase, msg.failsafe_name, msg.failsafe_reason)

    def on_truth(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.position = (p.x, p.y, p.z)
            self.worst = max(self.worst, self.plane.distance(self.position))

    def reset_worst(self):
        with self.lock:
            self.worst = self.plane.distance(self.position)

    def wait_for(self, predicate, timeout_s, what):
        """Waits in sim time for predicate(status); returns the sim time it took."""
        start = rospy.get_time()
        while not rospy.is_shutdown():
            with self.lock:
                ok = self.status is not None and predicate(self.status)
                state = self.status.state_name if self.status else "no status"
                reason = self.status.failsafe_reason if self.status else ""
            if ok:
                return rospy.get_time() - start
            if rospy.get_time() - start > timeout_s:
                self.fail("timed out after %.1f s (sim) waiting for %s (controller %s, failsafe: %s)"
                          % (timeout_s, what, state, reason))
            rospy.sleep(0.02)
        self.fail("shut down while waiting for %s" % what)

    def fly_onto_the_surface(self):
        # The controller's status can report odometry before this checker has its first pose.
        self.wait_for(lambda s: s.odometry_ok and self.position is not None, 30.0, "odometry")
        with self.lock:
            self.ground_z = self.position[2]  # base_link on the ground
        self.action("takeoff")
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_HOLD, 30.0, "the take-off")
        self.send(True)
        self.action("engage")
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_HOLD and s.on_surface, 30.0,
                      "the approach")
        self.send(True, 0.3)
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_TELEOP, 3.0, "tele-operation")

    def landed(self, timeout_s):
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_IDLE, timeout_s, "the MAV on the ground")
        rospy.sleep(0.5)
        with self.lock:
            return self.position

    def saw(self, predicate):
        with self.lock:
            return any(predicate(s) for _, s in self.states)

    # --- the three failsafes ---------------------------------------------------------------
    def test_failsafe(self):
        getattr(self, "check_" + self.trigger)()

    def check_link(self):
        land_s = rospy.get_param("~link_lost_land_s")
        self.fly_onto_the_surface()
        rospy.sleep(2.0)
        # A short loss: hold on the surface, then the operator flies again.
        self.reset_worst()
        self.send(False)
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_HOLD and s.on_surface, 1.0,
                      "the hold on a lost link")
        self.wait_for(lambda s: s.failsafe == ControllerStatus.FAILSAFE_HOLD and s.failsafe_link_lost
                      and "operator link lost" in s.failsafe_reason, 0.5, "FAILSAFE_HOLD with its reason")
        with self.lock:
            self.assertGreater(self.status.failsafe_land_in_s, land_s - 1.5)
        rospy.sleep(1.5)
        self.send(True, 0.3)
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_TELEOP
                      and s.failsafe == ControllerStatus.FAILSAFE_NONE, 1.0, "tele-operation again")
        rospy.sleep(2.0)
        # For good: hold, then land after link_lost_land_s, backing away from the plane.
        self.send(False)
        lost_at = rospy.get_time()
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_HOLD, 1.0, "the hold")
        self.reset_worst()
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_LANDING, land_s + 2.0, "the landing")
        landing_after = rospy.get_time() - lost_at
        with self.lock:
            held_worst = self.worst
            status = self.status
        rospy.loginfo("failsafe_check: link lost: landing %.2f s after the last command, %.1f cm "
                      "from the plane at most while holding", landing_after, 100 * held_worst)
        self.assertGreaterEqual(landing_after, land_s, "landed before failsafe/link_lost_land_s")
        self.assertLessEqual(landing_after, land_s + 1.0, "landed late")
        self.assertLess(held_worst, 0.10, "the MAV left its surface while holding")
        self.assertEqual(status.failsafe, ControllerStatus.FAILSAFE_LAND)
        self.assertIn("operator link lost", status.failsafe_reason)
        self.check_backed_away_and_landed()

    def check_backed_away_and_landed(self):
        self.wait_for(lambda s: s.landing_phase == ControllerStatus.LANDING_AUTOPILOT, 20.0,
                      "the autopilot's landing after the back-away")
        self.assertTrue(self.saw(lambda s: s.landing_phase == ControllerStatus.LANDING_BACK_AWAY),
                        "the landing did not back away first")
        end = self.landed(30.0)
        in_front = self.plane.in_front(end)
        rospy.loginfo("failsafe_check: on the ground at (%.2f, %.2f, %.2f), %.2f m in front of the plane",
                      end[0], end[1], end[2], in_front)
        self.assertLess(end[2] - self.ground_z, 0.05, "not on the ground")
        # The autopilot's own descent (levelled, without our setpoints) drifts by ~0.2 m in the
        # simulator; without the back-away the MAV would land on the surface's line (0 m).
        self.assertGreater(in_front, rospy.get_param("~min_landing_clearance_m"),
                           "landed too close to the plane")
        self.assertLess(in_front, self.clearance_m + 0.3, "landed far from where it flew")

    def check_odometry(self):
        land_s = rospy.get_param("~odometry_lost_land_s")
        self.fly_onto_the_surface()
        rospy.sleep(2.0)
        while self.blackout_pub.get_num_connections() == 0 and not rospy.is_shutdown():
            rospy.sleep(0.1)
        # 1 s: tele-operation stopped, within 10 cm of the surface, then flown again.
        self.reset_worst()
        self.blackout_pub.publish(Float64(1.0))
        self.wait_for(lambda s: s.failsafe_odometry_lost and s.failsafe == ControllerStatus.FAILSAFE_HOLD
                      and "no odometry" in s.failsafe_reason, 1.0, "FAILSAFE_HOLD on lost odometry")
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_HOLD, 1.0, "tele-operation stopped")
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_TELEOP, 3.0, "tele-operation again")
        rospy.sleep(2.0)
        with self.lock:
            worst_1s = self.worst
        rospy.loginfo("failsafe_check: 1 s without odometry: %.1f cm from the plane at most", 100 * worst_1s)
        self.assertLess(worst_1s, 0.10, "a 1 s odometry loss took the MAV more than 10 cm off its surface")
        # 10 s: the MAV lands after odometry_lost_land_s instead of drifting.
        with self.lock:
            start = self.position
        self.blackout_pub.publish(Float64(10.0))
        t0 = rospy.get_time()
        self.wait_for(lambda s: s.failsafe == ControllerStatus.FAILSAFE_LAND, land_s + 1.0,
                      "the failsafe landing")
        landing_after = rospy.get_time() - t0
        with self.lock:
            status = self.status
        self.assertGreaterEqual(landing_after, land_s - 0.2, "landed before failsafe/odometry_lost_land_s")
        self.assertIn("no odometry", status.failsafe_reason)
        end = self.landed(10.0 - landing_after)  # on the ground before the odometry is back
        on_ground_after = rospy.get_time() - t0
        drift = math.sqrt((end[0] - start[0]) ** 2 + (end[1] - start[1]) ** 2)
        towards = self.plane.in_front(start) - self.plane.in_front(end)
        rospy.loginfo("failsafe_check: 10 s without odometry: landing %.2f s after the loss, on the "
                      "ground %.2f s after it, %.2f m from where it was lost (%.2f m towards the plane)",
                      landing_after, on_ground_after, drift, towards)
        self.assertLess(end[2] - self.ground_z, 0.05, "not on the ground")
        # Without odometry the autopilot only levels the MAV: it glides on with the velocity it
        # had (along the plane here), but not into the structure.
        self.assertLess(towards, rospy.get_param("~max_drift_towards_m"), "drifted towards the plane")
        self.assertFalse(self.saw(lambda s: s.landing_phase == ControllerStatus.LANDING_BACK_AWAY),
                         "backed away without odometry")

    def check_battery(self):
        self.fly_onto_the_surface()
        self.wait_for(lambda s: s.failsafe == ControllerStatus.FAILSAFE_WARN and s.failsafe_battery_low
                      and "battery" in s.failsafe_reason, 30.0, "the battery warning")
        with self.lock:
            warned = self.status
        self.assertIn(warned.state, (ControllerStatus.STATE_TELEOP, ControllerStatus.STATE_HOLD),
                      "the warning must leave the operator flying")
        self.assertLess(warned.battery_percent, rospy.get_param("~battery_warn_percent"))
        self.wait_for(lambda s: s.state == ControllerStatus.STATE_LANDING, 30.0, "the battery landing")
        with self.lock:
            status = self.status
        self.assertEqual(status.failsafe, ControllerStatus.FAILSAFE_LAND)
        self.assertTrue(status.failsafe_battery_critical)
        self.assertIn("battery", status.failsafe_reason)
        self.assertLess(status.battery_percent, rospy.get_param("~battery_land_percent"))
        self.assertGreater(status.battery_percent, rospy.get_param("~battery_land_percent") - 2.0,
                           "landed late")
        self.check_backed_away_and_landed()


if __name__ == "__main__":
    rospy.init_node("failsafe_check")
    rostest.rosrun("surface_teleop", "failsafe_check", FailsafeCheck, sys.argv)
