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

The link is authenticated (doc/command_link.md): the checker creates the pre-shared key and
copies it to each host. While the operator flies, an attacker on the ground host (another
node, no key) sends forged, tampered, unknown-key, future-stamped, replayed and reordered
commands and forged mission actions: every one must be refused and counted, and the operator
keeps control (TELEOP, link ok, the operator's direction) throughout. Then the ground station
is replaced by an operator station with the ground station's key whose clock steps by +1 h and
back by -1 h: its commands must be flown again within 1 s of each step.

`two_hosts_test.py --probe` is the probe (run by the checker inside the on-board namespace),
`--attacker` and `--station` the two senders run inside the ground namespace.
"""
import copy
import json
import math
import os
import queue
import random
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
from command_auth import Signer, create_key_file  # noqa: E402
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
PROBE_KEY_ID = 4  # the probe calls the mission actions with the tools' key
GROUND_KEY_ID = 1  # the ground station's key, used by the operator station after it
MAX_RECOVERY_S = 1.0  # a clock step of the ground station is followed within this (issue 11)
ATTACK_EACH = 40  # messages of each kind the attacker sends


def emit(record, lock=threading.Lock()):
    with lock:
        sys.stdout.write(json.dumps(record) + "\n")
        sys.stdout.flush()


# --- probe: runs inside the on-board namespace ----------------------------------------------

def probe_main():
    import rospy
    import yaml
    from nav_msgs.msg import Odometry
    from surface_teleop.msg import ControllerStatus, TeleopCommand
    from surface_teleop.srv import AuthenticatedAction, AuthenticatedActionRequest

    surface = yaml.safe_load(open(sys.argv[2]))["surface"]
    signer = Signer(sys.argv[3], PROBE_KEY_ID)
    actions = {"takeoff": AuthenticatedActionRequest.TAKEOFF,
               "engage": AuthenticatedActionRequest.ENGAGE}
    assert surface["type"] == "cylinder", "the probe measures the distance to a cylinder"
    cx, cy, z0 = surface["point"]
    radius, height = surface["radius"], surface["height"]
    state = {"status": None, "distance_m": None, "commands": 0, "enabled_commands": 0}
    lock = threading.Lock()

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
        service = "/surface_controller/authenticated_action"
        for line in sys.stdin:
            action = line.strip()
            try:
                rospy.wait_for_service(service, timeout=30.0)
                req = AuthenticatedActionRequest(action=actions[action], stamp=rospy.Time.now())
                answer = rospy.ServiceProxy(service, AuthenticatedAction)(signer.sign_action(req))
                emit({"call": action, "success": answer.success, "message": answer.message})
            except (rospy.ROSException, rospy.ServiceException) as err:
                emit({"call": action, "success": False, "message": str(err)})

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
                              link_ok=s.teleop_link_ok, odometry_ok=s.odometry_ok,
                              v_operator_2=s.v_operator_2, authenticated=s.link_authenticated,
                              rejected=s.commands_rejected, bad_tag=s.commands_refused_bad_tag,
                              unknown_key=s.commands_refused_unknown_key,
                              replay=s.commands_refused_replay, stale=s.commands_refused_stale,
                              future=s.commands_refused_future,
                              actions_refused=s.actions_refused)
        emit(record)
        time.sleep(0.05)


# --- ground-side senders: run inside the ground namespace -----------------------------------

def attacker_main():
    """An intruder on the ground host, without the key: on "attack" from stdin it sniffs the
    operator's commands, then sends ATTACK_EACH messages of each kind, paced so that no
    subscriber queue overflows (each one must reach the controller to be counted), and
    reports how many of each it sent."""
    import rospy
    from surface_teleop.msg import TeleopCommand
    from surface_teleop.srv import AuthenticatedAction, AuthenticatedActionRequest

    sniffed = []
    rospy.init_node("operator_console", disable_signals=True)
    rospy.Subscriber("/teleop/command", TeleopCommand,
                     lambda m: sniffed.append((time.time(), m)), queue_size=100)
    pub = rospy.Publisher("/teleop/command", TeleopCommand, queue_size=100)
    own_key = os.path.join(os.environ["ROS_HOME"], "attacker.key")
    create_key_file(own_key, key_ids=(GROUND_KEY_ID, 99))
    guessed, unknown = Signer(own_key, GROUND_KEY_ID), Signer(own_key, 99)

    def hostile():
        m = TeleopCommand(enable=True, v_tangential_2=-0.4, sequence=random.randint(1, 2 ** 31))
        m.header.stamp = rospy.Time.now()
        return m

    def send(messages):
        for m in messages:
            pub.publish(m)
            time.sleep(0.02)
        return len(messages)

    for line in sys.stdin:
        if line.strip() != "attack":
            continue
        # Genuine commands old enough that the controller has surely taken them already.
        old = []
        while pub.get_num_connections() < 1 or len(old) < 2 * ATTACK_EACH:
            time.sleep(0.1)
            old = [m for t, m in list(sniffed) if t < time.time() - 1.0][-2 * ATTACK_EACH:]
        sent = {}
        sent["unsigned"] = send([hostile() for _ in range(ATTACK_EACH)])
        random_tags = []
        for _ in range(ATTACK_EACH):
            m = hostile()
            m.key_id, m.counter, m.tag = GROUND_KEY_ID, 2 ** 40, os.urandom(32)
            random_tags.append(m)
        sent["random_tag"] = send(random_tags)
        sent["guessed_key"] = send([guessed.sign_command(hostile()) for _ in range(ATTACK_EACH)])
        sent["unknown_key"] = send([unknown.sign_command(hostile()) for _ in range(ATTACK_EACH)])
        tampered = []
        for m in old[:ATTACK_EACH]:  # genuine tags, the content changed: reversed, 1 h ahead
            m = copy.deepcopy(m)
            m.v_tangential_2 = -m.v_tangential_2
            m.header.stamp += rospy.Duration(3600.0)
            tampered.append(m)
        sent["future_tampered"] = send(tampered)
        sent["replayed"] = send(old[-ATTACK_EACH:])
        sent["reordered"] = send(list(reversed(old[:ATTACK_EACH])))
        actions = 0
        for action in (AuthenticatedActionRequest.LAND, AuthenticatedActionRequest.SET_SURFACE):
            for _ in range(5):
                req = AuthenticatedActionRequest(action=action, stamp=rospy.Time.now(),
                                                 key_id=GROUND_KEY_ID, counter=2 ** 41,
                                                 tag=os.urandom(32))
                if action == AuthenticatedActionRequest.SET_SURFACE:
                    req = guessed.sign_action(req)
                rospy.ServiceProxy("/surface_controller/authenticated_action",
                                   AuthenticatedAction)(req)
                actions += 1
        plain_land = True
        try:
            rospy.wait_for_service("/surface_controller/land", timeout=1.0)
        except rospy.ROSException:
            plain_land = False
        emit({"attack_done": sent, "actions": actions, "plain_land_offered": plain_land})


def station_main():
    """An operator station with the ground station's key (and counter file): 50 Hz commands,
    tele-operating at the speed given on stdin ("v <m/s>"); "offset <s>" steps its clock,
    "glitch" sends one command stamped an hour ahead. Reports the sim time of each change."""
    import rospy
    from surface_teleop.msg import TeleopCommand

    rospy.init_node("operator_station", disable_signals=True)
    signer = Signer(sys.argv[2], GROUND_KEY_ID)
    pub = rospy.Publisher("/teleop/command", TeleopCommand, queue_size=10)
    state = {"v2": 0.0, "offset": 0.0, "glitch": False, "changed": None}
    lock = threading.Lock()

    def read_commands():
        for line in sys.stdin:
            word, _, value = line.strip().partition(" ")
            with lock:
                if word == "v":
                    state["v2"] = float(value)
                elif word == "offset":
                    state["offset"] = float(value)
                elif word == "glitch":
                    state["glitch"] = True
                state["changed"] = word

    threading.Thread(target=read_commands, daemon=True).start()
    sequence = 0
    while not rospy.is_shutdown():
        with lock:
            m = TeleopCommand(enable=True, v_tangential_2=state["v2"])
            offset = state["offset"]
            if state["glitch"]:
                m.v_tangential_2, offset, state["glitch"] = -0.4, offset + 3600.0, False
            changed, state["changed"] = state["changed"], None
        sequence += 1
        m.sequence = sequence
        now = rospy.Time.now()
        m.header.stamp = now + rospy.Duration(offset)
        pub.publish(signer.sign_command(m))
        if changed:
            emit({"station": changed, "t": now.to_sec()})
        time.sleep(0.02)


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

    def make_keys(self):
        """The pre-shared key, created on the on-board host and copied to the ground host."""
        self.onboard_key = os.path.join(self.workdir, "onboard_keys", "command_link.key")
        self.ground_key = os.path.join(self.workdir, "ground_keys", "command_link.key")
        create_key_file(self.onboard_key)
        os.makedirs(os.path.dirname(self.ground_key), mode=0o700)
        shutil.copyfile(self.onboard_key, self.ground_key)
        os.chmod(self.ground_key, 0o600)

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
            if "call" in record or "attack_done" in record or "station" in record:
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
            for process, name in ((self.onboard, "onboard"), (self.ground, "ground"),
                                  (self.station, "station")):
                if process is not None and process.poll() is not None:
                    self.fail("%s side exited while waiting for %s:\n%s" % (name, what, self.log_tail(name)))
            time.sleep(0.05)
        self.fail("timed out waiting for %s (last probe record: %s)\non-board log:\n%s"
                  % (what, self.latest, self.log_tail("onboard")))

    def tell(self, process, line, limit_s=60.0):
        """A line to a helper process; returns its next report."""
        process.stdin.write(line + "\n")
        process.stdin.flush()
        try:
            return self.answers.get(timeout=limit_s)
        except queue.Empty:
            self.fail("no answer to %r" % line)

    def call(self, action):
        answer = self.tell(self.probe, action)
        self.assertTrue(answer["success"], "%s refused: %s" % (action, answer["message"]))

    def note(self, text, record):
        """Progress in the test's output: what a reader of a failed run needs first."""
        sys.stderr.write("two_hosts: %s: %s\n" % (text, json.dumps(record)))

    def check_near_surface(self, record):
        if record.get("distance_m") is not None:
            self.max_distance_m = max(self.max_distance_m, record["distance_m"])

    # --- the test -------------------------------------------------------------------------

    def test_link_loss_holds_on_the_surface_and_recovers(self):
        self.onboard = self.ground = self.station = None
        self.make_keys()
        self.make_network()
        surface_file = os.path.join(self.package, "config", "surfaces", "cylinder.yaml")
        self.onboard = self.start(self.onboard_ns, ONBOARD_IP, "onboard", [
            "roslaunch", "surface_teleop", "onboard.launch", "surface:=cylinder",
            "localization:=ground_truth",  # a test of the link: the VO loop has tests of its own
            "key_file:=" + self.onboard_key,
            "initial_pose_file:=" + os.path.join(self.package, "config", "scenarios", "cylinder.yaml")])
        fifo = os.path.join(self.workdir, "js0")
        self.gamepad = FifoGamepad(fifo)
        self.ground = self.start(self.ground_ns, GROUND_IP, "ground", [
            "roslaunch", "--wait", "surface_teleop", "ground_station.launch", "rviz:=false",
            "input:=joystick", "device:=" + fifo, "key_file:=" + self.ground_key])
        self.probe = self.start(self.onboard_ns, ONBOARD_IP, "probe", [
            sys.executable, os.path.abspath(__file__), "--probe",
            surface_file, self.onboard_key], stdout=subprocess.PIPE)
        threading.Thread(target=self.read_probe, args=(self.probe,), daemon=True).start()

        # Operator commands cross the link before anything flies.
        self.note("commands arrive", self.wait_for(
            lambda r: "state" in r and r["commands"] > 50, 120.0,
            "the controller's status and commands from the ground station"))
        self.assertTrue(self.latest.get("authenticated"), "the controller does not authenticate")
        self.call("takeoff")
        self.wait_for(lambda r: r.get("state") == "HOLD", 90.0, "the end of the take-off")
        self.call("engage")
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

        self.attack_from_the_ground_host()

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

        self.clock_steps_of_the_ground_station()

    def attack_from_the_ground_host(self):
        attacker = self.start(self.ground_ns, GROUND_IP, "attacker", [
            sys.executable, os.path.abspath(__file__), "--attacker"], stdout=subprocess.PIPE)
        threading.Thread(target=self.read_probe, args=(attacker,), daemon=True).start()
        before = self.wait_for(lambda r: r.get("state") == "TELEOP", 10.0, "TELEOP before the attack")
        direction = math.copysign(1.0, before["v_operator_2"])
        self.note("attack from the ground host", before)

        def operator_keeps_control(record):
            self.check_near_surface(record)
            self.assertEqual(record.get("state"), "TELEOP", "the attack took the MAV out of TELEOP")
            self.assertTrue(record.get("link_ok"), "the operator's link was lost under attack")
            self.assertGreater(direction * record["v_operator_2"], 0.0,
                               "a forged command was flown: %s" % record)

        done = self.tell(attacker, "attack", limit_s=120.0)
        sent = sum(done["attack_done"].values())
        self.assertFalse(done["plain_land_offered"], "the unauthenticated land service is offered")
        # Only the authentication refusals: an honest command the guard finds late under load
        # would count in stale, not here.
        counted = lambda r: r["bad_tag"] + r["unknown_key"] + r["replay"]
        after = self.wait_for(
            lambda r: counted(r) - counted(before) >= sent
            and r["actions_refused"] - before["actions_refused"] >= done["actions"], 10.0,
            "every forged message counted", each=operator_keeps_control)
        self.note("attack done: %s" % done, after)
        self.assertEqual(counted(after) - counted(before), sent, "refusals by reason: %s" % after)
        self.assertEqual(after["unknown_key"] - before["unknown_key"], ATTACK_EACH)
        self.assertEqual(after["replay"] - before["replay"], 2 * ATTACK_EACH)
        self.assertEqual(after["actions_refused"] - before["actions_refused"], done["actions"])
        self.wait_for(lambda r: r["t"] >= after["t"] + 1.0, 10.0, "1 s after the attack",
                      each=operator_keeps_control)
        stop_group(attacker)

    def clock_steps_of_the_ground_station(self):
        """The ground station restarts as an operator station with the same key and counter,
        whose clock then steps by +1 h and back: flown again within MAX_RECOVERY_S."""
        stop_group(self.ground)
        self.ground = None
        self.station = self.start(self.ground_ns, GROUND_IP, "station", [
            sys.executable, os.path.abspath(__file__), "--station", self.ground_key],
            stdout=subprocess.PIPE)
        threading.Thread(target=self.read_probe, args=(self.station,), daemon=True).start()
        self.tell(self.station, "v 0.35")
        fast = self.wait_for(lambda r: r.get("state") == "TELEOP" and r["v_operator_2"] > 0.2,
                             60.0, "TELEOP from the operator station")
        self.note("operator station flies", fast)

        def teleop(record):
            self.check_near_surface(record)
            self.assertEqual(record.get("state"), "TELEOP", "left TELEOP: %s" % record)
            self.assertGreater(record["v_operator_2"], 0.0, "the glitch was flown: %s" % record)

        # One command an hour ahead (a bad clock reading): refused, and no lock-out.
        self.tell(self.station, "glitch")
        self.wait_for(lambda r: r["future"] > fast["future"], 10.0, "the glitch refused",
                      each=teleop)
        for step, v2 in ((3600.0, 0.15), (0.0, 0.2)):
            level = self.latest["v_operator_2"]
            self.tell(self.station, "v %.2f" % v2)
            changed = self.wait_for(lambda r: abs(r["v_operator_2"] - level) > 0.05, 10.0,
                                    "the new speed before the step", each=teleop)
            level = changed["v_operator_2"]
            stepped = self.tell(self.station, "offset %.0f" % step)
            self.tell(self.station, "v %.2f" % (0.5 - v2))
            back = self.wait_for(lambda r: abs(r["v_operator_2"] - level) > 0.05, 10.0,
                                 "commands flown after a clock step of %+.0f s" % (step or -3600),
                                 each=teleop)
            recovery = back["t"] - stepped["t"]
            self.note("clock step %+.0f s: flown again after %.2f s" % (step or -3600.0, recovery),
                      back)
            self.assertLessEqual(recovery, MAX_RECOVERY_S)
        self.assertLessEqual(self.max_distance_m, MAX_DISTANCE_M)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--probe":
        probe_main()
    elif len(sys.argv) > 1 and sys.argv[1] == "--attacker":
        attacker_main()
    elif len(sys.argv) > 1 and sys.argv[1] == "--station":
        station_main()
    else:
        import rospy
        import rostest
        rospy.init_node("two_hosts_test")
        rostest.rosrun("surface_teleop", "two_hosts", TwoHosts, sys.argv)
