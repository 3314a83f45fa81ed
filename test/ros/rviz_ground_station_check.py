#!/usr/bin/python3
"""rostest checker: rviz loads config/rviz/ground_station.rviz and the operator panel.

Starts Xvfb on a display it picks (-displayfd: never one in use), then rviz with the ground
station's config on the running simulation (test/ros/rviz_ground_station.test flies the cylinder
mission from the ground). Once the MAV is tele-operated on the surface it takes a screenshot of
the screen and checks what an operator would notice: rviz is up, the panel plugin was created and
receives the controller's status, its Detected cylinder box showed the accepted candidate, every
display of the config subscribed to its topic, a panel button calls
the controller and shows its answer, rviz reported no load error, and the 3D view actually
shows something. Everything it started is stopped at the end.
"""
import os
import re
import subprocess
import sys
import time
import unittest

import rosgraph
import rospy
import rostest
from surface_teleop.msg import ControllerStatus

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rviz_session import RvizSession  # noqa: E402

# Topics the config's displays and the panel subscribe to (config/rviz/ground_station.rviz).
EXPECTED_SUBSCRIPTIONS = [
    "/surface_controller/status",   # operator panel
    "/surface_controller/markers",  # surface, edges, reference, distance
    "/state/odometry",              # flown trajectory
    "/stereo/left/image_raw",       # stereo image
    "/stereo/points",               # point cloud
    "/map/mesh",                    # TSDF mesh
    "/tf",                          # TF and robot model
]
PANEL_CREATED = "surface_teleop/OperatorPanel: watching /surface_controller/status"
PANEL_RECEIVING = "surface_teleop/OperatorPanel: receiving /surface_controller/status"
# The mission starts on the ground: the panel's Detected cylinder box shows the accepted candidate
# (latched: whenever rviz starts).
PANEL_CANDIDATE = "surface_teleop/OperatorPanel: Detected cylinder: candidate "
TAKEOFF_REFUSED = ("surface_teleop/OperatorPanel: /surface_controller/takeoff: refused: "
                   "take-off needs IDLE")
# rviz's own messages when a plugin, display or config cannot be loaded.
LOAD_ERROR = re.compile(r"\[ERROR\]|failed to load|failed to create|could not load|"
                        r"PluginlibFactory|not found|exception", re.IGNORECASE)
# Debian's rviz asks for a package that does not exist there; harmless (ARCHITECTURE.md 8).
# rospack's second line about it is the generic "[librospack]: error while executing command".
HARMLESS = re.compile(r"media_export|^\[librospack\]: error while executing command$")
RVIZ_NODE = "/rviz_ground_station_test"
BACKGROUND = (48, 48, 48)  # Global Options/Background Color of the config


def read_ppm(path):
    """Pixels of a binary PPM (P6, 8 bit) as (width, height, bytes)."""
    with open(path, "rb") as f:
        data = f.read()
    fields = []
    pos = 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P6" and fields[3] == b"255", "not an 8-bit P6 image"
    width, height = int(fields[1]), int(fields[2])
    return width, height, data[pos + 1:pos + 1 + 3 * width * height]


class RvizGroundStation(unittest.TestCase):
    def setUp(self):
        self.config = rospy.get_param("~config")
        self.screenshot = rospy.get_param("~screenshot")
        self.teleop_s = rospy.get_param("~teleop_before_screenshot_s", 12.0)
        self.session = RvizSession(self.config, RVIZ_NODE)
        self.workdir = self.session.workdir
        self.status = None
        rospy.Subscriber("/surface_controller/status", ControllerStatus, self.on_status)

    def tearDown(self):
        self.session.stop()

    def on_status(self, msg):
        self.status = msg

    def rviz_log(self):
        return self.session.log()

    def wait_until(self, condition, limit_s, what):
        """Waits (wall time: bounds a failing test, measures nothing) for condition()."""
        end = time.time() + limit_s
        while time.time() < end and not rospy.is_shutdown():
            if condition():
                return
            self.assertTrue(self.session.running(), "rviz exited while waiting for %s:\n%s"
                            % (what, self.rviz_log()[-3000:]))
            time.sleep(0.2)
        self.fail("timed out waiting for %s; rviz said:\n%s" % (what, self.rviz_log()[-3000:]))

    def rviz_subscriptions(self):
        _, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()
        return {topic for topic, nodes in subscribers if RVIZ_NODE in nodes}

    def start_rviz(self):
        """rviz up with the panel receiving. A crash on the way is restarted once, with its log
        kept in <screenshot>.crash.log: rviz under software GL died of SIGSEGV
        in 2 of about 15 runs, right after the panel subscribed (doc/development.md); twice
        fails."""
        display = self.session.start()
        try:
            self.wait_until(lambda: PANEL_RECEIVING in self.rviz_log(), 60.0,
                            "the operator panel to receive the controller's status")
            return display
        except AssertionError:
            if not self.session.crashed():
                raise
        crash_log = self.screenshot + ".crash.log"
        with open(crash_log, "w") as f:
            f.write(self.rviz_log())
        rospy.logwarn("rviz crashed before the panel received the status (log: %s):"
                      " restarting it once\n%s", crash_log, self.rviz_log()[-2000:])
        display = self.session.restart_rviz()
        self.wait_until(lambda: PANEL_RECEIVING in self.rviz_log(), 60.0,
                        "the operator panel to receive the controller's status (rviz restarted)")
        return display

    def test_rviz_shows_the_ground_station(self):
        display = self.start_rviz()
        self.assertIn(PANEL_CREATED, self.rviz_log())
        self.wait_until(lambda: set(EXPECTED_SUBSCRIPTIONS) <= self.rviz_subscriptions(), 30.0,
                        "rviz to subscribe to every display's topic")

        # The picture worth looking at: the MAV on the surface, some trail behind it.
        self.wait_until(lambda: self.status is not None
                        and self.status.state == ControllerStatus.STATE_TELEOP, 240.0,
                        "the scripted operator to fly on the surface (TELEOP)")
        self.assertIn(PANEL_CANDIDATE, self.rviz_log(), "the panel showed no detected cylinder")
        end = rospy.get_time() + self.teleop_s
        self.wait_until(lambda: rospy.get_time() >= end, 120.0, "some tele-operation")

        ppm = os.path.join(self.workdir, "screen.ppm")
        env = dict(os.environ, DISPLAY=display)
        subprocess.run(["import", "-window", "root", self.screenshot], env=env, check=True,
                       timeout=60)
        subprocess.run(["convert", self.screenshot, "-depth", "8", "ppm:" + ppm], check=True,
                       timeout=60)
        rospy.loginfo("screenshot: %s", self.screenshot)
        self.assertTrue(self.session.running(), "rviz died")

        # A panel button pressed as an operator would (its Alt+T mnemonic, keyboard focus on
        # rviz): take-off while tele-operating must come back refused, with the controller's
        # reason, through the panel's asynchronous call.
        windows = subprocess.run(["xdotool", "search", "--onlyvisible", "--name", "RViz"], env=env,
                                 stdout=subprocess.PIPE, text=True, timeout=30).stdout.split()
        self.assertTrue(windows, "no visible rviz window on the display")
        subprocess.run(["xdotool", "windowfocus", "--sync", windows[0]], env=env, check=True,
                       timeout=30)
        subprocess.run(["xdotool", "key", "alt+t"], env=env, check=True, timeout=30)
        self.wait_until(lambda: TAKEOFF_REFUSED in self.rviz_log(), 30.0,
                        "the panel to show the controller's answer to take-off")

        errors = [line for line in self.rviz_log().splitlines()
                  if LOAD_ERROR.search(line) and not HARMLESS.search(line)]
        self.assertEqual(errors, [], "rviz reported errors:\n" + "\n".join(errors))

        width, height, pixels = read_ppm(ppm)
        self.assertEqual((width, height), (1280, 800))
        # The middle of the screen is the 3D view (docks left and right, config's window state).
        # Dark pixels say it is the render view, not a light Qt panel; pixels off the background
        # colour say the scene (surface, MAV, trail) is drawn.
        dark = drawn = total = 0
        for y in range(15 * height // 100, 85 * height // 100, 4):
            row = y * width * 3
            for x in range(32 * width // 100, 62 * width // 100, 4):
                r, g, b = pixels[row + 3 * x:row + 3 * x + 3]
                total += 1
                dark += (r + g + b) < 3 * 120
                drawn += max(abs(r - BACKGROUND[0]), abs(g - BACKGROUND[1]), abs(b - BACKGROUND[2])) > 12
        rospy.loginfo("3D view: %.0f %% dark, %.0f %% off the background", 100.0 * dark / total,
                      100.0 * drawn / total)
        self.assertGreater(dark / total, 0.5, "the middle of the screen is not the 3D view")
        self.assertGreater(drawn / total, 0.05, "the 3D view shows (almost) only background")
        self.assertGreater(len(set(pixels[i:i + 3] for i in range(0, len(pixels), 3 * 97))), 50,
                           "the screen has almost no colours: blank or not rendered")


if __name__ == "__main__":
    rospy.init_node("rviz_ground_station_check")
    rostest.rosrun("surface_teleop", "rviz_ground_station_check", RvizGroundStation, sys.argv)
