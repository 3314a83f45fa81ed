#!/usr/bin/python3
"""rostest checker: the on-board side and the ground station on two "hosts" over one link.

Two network namespaces joined by a veth pair stand in for the NUC and the operator's laptop
(a private /30 that exists only inside them). The on-board side (launch/onboard.launch: its own
ROS master, surface_controller, m100_sim, ground-truth localization) runs in one, the ground
station (launch/ground_station.launch without rviz: the real ground_station_joystick, reading a
FIFO that this checker feeds with js_event records like a gamepad) in the other, each with its
ROS_MASTER_URI and ROS_IP. A probe node on the on-board side reports the controller's status,
the ground-truth distance to the surface and the commands that arrive.

The flight: take-off, engage onto the cylinder, dead-man held and stick deflected: TELEOP. Then
the link is cut (`ip link set down` on the ground side): the controller must see the loss
(teleop_link_ok false), hold on the surface and keep the MAV within 10 cm of it while no
command arrives; the link is restored and tele-operation must resume. Whatever happens, the
namespaces and every process started here are removed at the end.

`two_hosts_test.py --probe` is the probe (run by the checker inside the on-board namespace).
"""
import json
import math
import os
import queue
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from process_group import stop_group  # noqa: E402

ONBOARD_IP = "10.231.0.1"  # the /30 of the veth pair, only inside the two namespaces
GROUND_IP = "10.231.0.2"
PREFIX = 30
MASTER_URI = "http://%s:11311" % ONBOARD_IP
MAX_DISTANCE_M = 0.10  # the paper's 10 cm band (ARCHITECTURE.md 7)
HOLD_DURING_CUT_S = 8.0  # sim seconds the link stays cut once the loss is seen

# js_event records (linux/joystick.h) and the bindings of config/teleop/joystick.yaml.
JS_BUTTON, JS_AXIS, JS_INIT = 0x01, 0x02, 0x80
RIGHT_X_AXIS, ENABLE_BUTTON = 3, 5
STICK = 20000  # about 60 % deflection: a tangential speed well above the dead zone


# --- probe: runs inside the on-board namespace ----------------------------------------------

def probe_main():
    import rospy
    import yaml
    from nav_msgs.msg import Odometry
    from std_srvs.srv import Trigger
    from surface_teleop.msg import ControllerStatus, TeleopCommand

    surface = yaml.safe_load(open(sys.argv[2]))["surface"]
    assert surface["type"] == "cylinder", "the probe measures the distance to a cylinder"
    cx, cy, z0 = surface["point"]
    radius, height = surface["radius"], surface["height"]
    state = {"status": None, "distance_m": None, "commands": 0, "enabled_commands": 0}
    lock = threading.Lock()
    out_lock = threading.Lock()

    def emit(record):
        with out_lock:
            sys.stdout.write(json.dumps(record) + "\n")
            sys.stdout.flush()

    def on_status(msg):
        with lock:
            state["status"] = msg

    def on_truth(msg):
        p = msg.pose.pose.position
        radial = math.hypot(p.x - cx, p.y - cy) - radius
        above = max(z0 - p.z, p.z - (z0 + height), 0.0)
        with lock:
            state["distance_m"] = math.hypot(radial, above)

    def on_command(msg):
        with lock:
            state["commands"] += 1
            state["enabled_commands"] += bool(msg.enable)

    def serve_calls():
        for line in sys.stdin:
            service = line.strip()
            try:
                rospy.wait_for_service(service, timeout=30.0)
                answer = rospy.ServiceProxy(service, Trigger)()
                emit({"call": service, "success": answer.success, "message": answer.message})
            except (rospy.ROSException, rospy.ServiceException) as err:
                emit({"call": service, "success": False, "message": str(err)})

    rospy.init_node("two_hosts_probe", disable_signals=True)
    rospy.Subscriber("/surface_controller/status", ControllerStatus, on_status, queue_size=1)
    rospy.Subscriber("/sim/ground_truth/odometry", Odometry, on_truth, queue_size=1)
    rospy.Subscriber("/teleop/command", TeleopCommand, on_command, queue_size=100)
    threading.Thread(target=serve_calls, daemon=True).start()
    while not rospy.is_shutdown():
        with lock:
            s = state["status"]
            # The controller's stamps are sim time whatever this node's clock started with.
            record = {"t": s.header.stamp.to_sec() if s else None, "distance_m": state["distance_m"],
                      "commands": state["commands"], "enabled_commands": state["enabled_commands"]}
            if s is not None:
                record.update(state=s.state_name, on_surface=s.on_surface,
                              link_ok=s.teleop_link_ok, odometry_ok=s.odometry_ok)
        emit(record)
        time.sleep(0.05)


# --- checker: runs in the host namespace, as the rostest test node ---------------------------

def run(*cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=30)


class FifoGamepad:
    """A gamepad on a FIFO: the node's device. Re-sends the stick like a real stick's jitter, so
    the node's silence detection (a frozen deflected stick) does not trip."""

    def __init__(self, path):
        self.path = path
        os.mkfifo(path, 0o600)
        self.fd = -1
        self.enable = False
        self.stick = 0
        self.lock = threading.Lock()
        self.running = True
        self.thread = threading.Thread(target=self.loop, daemon=True)
        self.thread.start()

    def set(self, enable, stick):
        with self.lock:
            self.enable, self.stick = enable, stick

    def record(self, kind, number, value):
        return struct.pack("<IhBB", int(time.time() * 1000) & 0xFFFFFFFF, value, kind, number)

    def loop(self):
        while self.running:
            try:
                if self.fd < 0:
                    self.fd = os.open(self.path, os.O_WRONLY | os.O_NONBLOCK)
                    with self.lock:
                        initial = [self.record(JS_AXIS | JS_INIT, a, 0) for a in range(6)]
                        initial += [self.record(JS_BUTTON | JS_INIT, b, int(b == ENABLE_BUTTON and self.enable))
                                    for b in range(8)]
                    os.write(self.fd, b"".join(initial))
                with self.lock:
                    data = (self.record(JS_BUTTON, ENABLE_BUTTON, int(self.enable))
                            + self.record(JS_AXIS, RIGHT_X_AXIS, self.stick))
                os.write(self.fd, data)
            except OSError:  # not opened by the node yet, or closed by it: plug in again
                if self.fd >= 0:
                    os.close(self.fd)
                self.fd = -1
            time.sleep(0.1)

    def close(self):
        self.running = False
        self.thread.join(5.0)
        if self.fd >= 0:
            os.close(self.fd)
        os.unlink(self.path)


class TwoHosts(unittest.TestCase):
    def setUp(self):
        self.assertEqual(os.geteuid(), 0, "needs root: it creates network namespaces")
        self.assertIsNotNone(shutil.which("ip"), "needs iproute2 (ip)")
        tag = str(os.getpid())
        self.onboard_ns = "st_onboard_" + tag
        self.ground_ns = "st_ground_" + tag
        self.onboard_if = ("sto" + tag)[:15]
        self.ground_if = ("stg" + tag)[:15]
        self.namespaces = []
        self.processes = []
        self.gamepad = None
        self.records = queue.Queue()
        self.latest = {}
        self.answers = queue.Queue()
        self.package = subprocess.run(["rospack", "find", "surface_teleop"], check=True,
                                      stdout=subprocess.PIPE, text=True).stdout.strip()
        self.workdir = tempfile.mkdtemp(prefix="two_hosts_")  # last: tearDown removes it

    def tearDown(self):
        if self.gamepad:
            self.gamepad.close()
        for process in reversed(self.processes):
            stop_group(process)
        for ns in self.namespaces:
            # Anything still alive in our namespaces was started by this test.
            pids = subprocess.run(["ip", "netns", "pids", ns], stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except ProcessLookupError:
                    pass
            subprocess.run(["ip", "netns", "del", ns], stderr=subprocess.DEVNULL)
        for process in self.processes:
            if process.stdout:
                process.stdout.close()
        shutil.rmtree(self.workdir, ignore_errors=True)

    # --- set-up ---------------------------------------------------------------------------

    def make_network(self):
        for ns in (self.onboard_ns, self.ground_ns):
            run("ip", "netns", "add", ns)
            self.namespaces.append(ns)
            run("ip", "-n", ns, "link", "set", "lo", "up")
        run("ip", "link", "add", self.onboard_if, "netns", self.onboard_ns, "type", "veth",
            "peer", "name", self.ground_if, "netns", self.ground_ns)
        for ns, interface, ip in ((self.onboard_ns, self.onboard_if, ONBOARD_IP),
                                  (self.ground_ns, self.ground_if, GROUND_IP)):
            run("ip", "-n", ns, "addr", "add", "%s/%d" % (ip, PREFIX), "dev", interface)
            run("ip", "-n", ns, "link", "set", interface, "up")

    def start(self, ns, ip, name, argv, stdout=None):
        """A process in a namespace with that host's ROS environment, in its own group."""
        host_specific = ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")
        env = {k: v for k, v in os.environ.items() if k not in host_specific}
        env.update(ROS_MASTER_URI=MASTER_URI, ROS_IP=ip, ROS_HOME=os.path.join(self.workdir, name),
                   ROSCONSOLE_STDOUT_LINE_BUFFERED="1", PYTHONUNBUFFERED="1")
        os.makedirs(env["ROS_HOME"], exist_ok=True)
        log = open(os.path.join(self.workdir, name + ".log"), "w")
        process = subprocess.Popen(["ip", "netns", "exec", ns] + argv, env=env,
                                   stdin=subprocess.PIPE if stdout else subprocess.DEVNULL,
                                   stdout=stdout or log, stderr=log, start_new_session=True,
                                   text=True)
        log.close()
        self.processes.append(process)
        return process

    def log_tail(self, name, chars=2500):
        try:
            with open(os.path.join(self.workdir, name + ".log")) as f:
                return f.read()[-chars:]
        except OSError:
            return ""

    def read_probe(self, probe):
        for line in probe.stdout:
            try:
                record = json.loads(line)
            except ValueError:
                continue
            if "call" in record:
                self.answers.put(record)
            else:
                self.records.put(record)

    # --- observation ----------------------------------------------------------------------

    def next_records(self):
        """The probe's records since the last call (the latest one is kept in self.latest)."""
        out = []
        while True:
            try:
                out.append(self.records.get_nowait())
            except queue.Empty:
                break
        if out:
            self.latest = out[-1]
        return out

    def wait_for(self, condition, limit_s, what, each=None):
        """Waits for a probe record satisfying condition; `each` sees every record meanwhile.
        Wall-time limits bound a failing test, they do not measure the system."""
        end = time.time() + limit_s
        while time.time() < end:
            for record in self.next_records():
                if each:
                    each(record)
                if condition(record):
                    return record
            for process, name in ((self.onboard, "onboard"), (self.ground, "ground")):
                if process is not None and process.poll() is not None:
                    self.fail("%s side exited while waiting for %s:\n%s" % (name, what, self.log_tail(name)))
            time.sleep(0.05)
        self.fail("timed out waiting for %s (last probe record: %s)\non-board log:\n%s"
                  % (what, self.latest, self.log_tail("onboard")))

    def call(self, service):
        self.probe.stdin.write(service + "\n")
        self.probe.stdin.flush()
        try:
            answer = self.answers.get(timeout=60.0)
        except queue.Empty:
            self.fail("no answer from %s" % service)
        self.assertTrue(answer["success"], "%s refused: %s" % (service, answer["message"]))

    def note(self, text, record):
        """Progress in the test's output: what a reader of a failed run needs first."""
        sys.stderr.write("two_hosts: %s: %s\n" % (text, json.dumps(record)))

    def check_near_surface(self, record):
        if record.get("distance_m") is not None:
            self.max_distance_m = max(self.max_distance_m, record["distance_m"])

    # --- the test -------------------------------------------------------------------------

    def test_link_loss_holds_on_the_surface_and_recovers(self):
        self.onboard = self.ground = None
        self.make_network()
        surface_file = os.path.join(self.package, "config", "surfaces", "cylinder.yaml")
        self.onboard = self.start(self.onboard_ns, ONBOARD_IP, "onboard", [
            "roslaunch", "surface_teleop", "onboard.launch", "surface:=cylinder",
            "localization:=ground_truth",  # a test of the link: the VO loop has tests of its own
            "initial_pose_file:=" + os.path.join(self.package, "config", "scenarios", "cylinder.yaml")])
        fifo = os.path.join(self.workdir, "js0")
        self.gamepad = FifoGamepad(fifo)
        self.ground = self.start(self.ground_ns, GROUND_IP, "ground", [
            "roslaunch", "--wait", "surface_teleop", "ground_station.launch", "rviz:=false",
            "input:=joystick", "device:=" + fifo])
        self.probe = self.start(self.onboard_ns, ONBOARD_IP, "probe", [
            sys.executable, os.path.abspath(__file__), "--probe",
            surface_file], stdout=subprocess.PIPE)
        threading.Thread(target=self.read_probe, args=(self.probe,), daemon=True).start()

        # Operator commands cross the link before anything flies.
        self.note("commands arrive", self.wait_for(
            lambda r: "state" in r and r["commands"] > 50, 120.0,
            "the controller's status and commands from the ground station"))
        self.call("/surface_controller/takeoff")
        self.wait_for(lambda r: r.get("state") == "HOLD", 90.0, "the end of the take-off")
        self.call("/surface_controller/engage")
        self.note("on the surface", self.wait_for(
            lambda r: r.get("state") == "HOLD" and r.get("on_surface"), 120.0,
            "the approach onto the surface"))

        # Dead-man held, stick deflected: tele-operation through the link.
        self.gamepad.set(enable=True, stick=STICK)
        self.max_distance_m = 0.0
        flying = self.wait_for(lambda r: r.get("state") == "TELEOP" and r.get("link_ok"), 30.0,
                               "TELEOP with commands from the ground station")
        self.note("tele-operated", flying)
        self.wait_for(lambda r: r["t"] >= flying["t"] + 3.0, 60.0, "3 s of tele-operation",
                      each=self.check_near_surface)
        self.assertGreater(self.latest["enabled_commands"], 0)

        # Cut the link on the ground station's side.
        self.note("cutting the link", self.latest)
        run("ip", "-n", self.ground_ns, "link", "set", self.ground_if, "down")
        lost = self.wait_for(lambda r: r.get("link_ok") is False, 20.0,
                             "the controller to notice the lost link", each=self.check_near_surface)
        self.wait_for(lambda r: r.get("state") == "HOLD" and r["t"] > lost["t"], 10.0,
                      "HOLD after the loss")
        held = self.latest
        self.note("loss seen, holding", held)
        self.assertTrue(held["on_surface"], "the MAV does not hold on the surface")

        def holds(record):
            self.check_near_surface(record)
            self.assertEqual(record.get("state"), "HOLD", "left HOLD while the link is cut")
            self.assertFalse(record.get("link_ok"), "link reported OK while cut")
            self.assertEqual(record["commands"], held["commands"], "a command crossed a cut link")

        self.wait_for(lambda r: r["t"] >= held["t"] + HOLD_DURING_CUT_S, 60.0,
                      "%.0f s of hold with the link cut" % HOLD_DURING_CUT_S, each=holds)
        self.assertLessEqual(self.max_distance_m, MAX_DISTANCE_M,
                             "the MAV left the 10 cm band while holding")

        # Restore the link: commands flow again and tele-operation resumes.
        self.note("restoring the link (max distance so far %.3f m)" % self.max_distance_m, self.latest)
        run("ip", "-n", self.ground_ns, "link", "set", self.ground_if, "up")
        back = self.wait_for(lambda r: r["enabled_commands"] > held["enabled_commands"] + 25
                      and r.get("state") == "TELEOP" and r.get("link_ok"), 90.0,
                      "commands and TELEOP after the link came back", each=self.check_near_surface)
        self.note("recovered", back)
        self.assertLessEqual(self.max_distance_m, MAX_DISTANCE_M,
                             "the MAV left the 10 cm band (max %.3f m)" % self.max_distance_m)

        self.gamepad.set(enable=False, stick=0)
        self.wait_for(lambda r: r.get("state") == "HOLD" and r.get("on_surface"), 30.0,
                      "HOLD on the surface when the dead-man is released")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--probe":
        probe_main()
    else:
        import rospy
        import rostest
        rospy.init_node("two_hosts_test")
        rostest.rosrun("surface_teleop", "two_hosts", TwoHosts, sys.argv)
