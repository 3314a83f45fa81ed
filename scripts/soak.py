#!/usr/bin/python3
"""soak: the adversarial operator on each surface, with forged commands injected meanwhile.

  scripts/run soak [minutes]      (sim minutes per surface, default 2)

Per surface it starts sim.launch (ground-truth localization, no camera, no scripted operator,
its own ROS master), takes off and engages through the authenticated link, then for the given
sim minutes plays an adversarial operator signed with key 1: random sticks at and past full
deflection, corners, orientation-mode flapping, NaN bursts, floods, link losses, dead-man
releases. Meanwhile an intruder without the key (test/ros/two_hosts_test.py --attacker, on the
same host) sends forged, random-tag, wrong-key, unknown-key, tampered, replayed and reordered
commands and forged actions in bursts. It prints per surface the maximum distance to the
surface and beyond its bounds (ground truth, flight_evaluator), the exits beyond 10 cm, the
commands sent and refused by reason, and the node deaths. Target: 0 exits beyond 10 cm,
0 deaths, 100 % of forged commands refused; exit status 1 when one is missed. (Until the
attitude-aided disturbance observer of 2026-12-18, a 2 m/s gust carried the ground-truth loop
12-15 cm out and the soak failed only beyond 15 cm; since, its maxima are 4-5 cm.)
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from command_auth import Signer, create_key_file  # noqa: E402
from flight_report import load_flight  # noqa: E402
from process_group import stop_group  # noqa: E402

RATE_HZ = 50.0
V_MAX = 0.5  # the controller's v_max (config/controller.yaml)
BAND_M = 0.10  # the target: an exit beyond it fails the soak
WIDE_BAND_M = 0.15  # also printed: the soak's former failure bound
STATE_TELEOP, STATE_HOLD = 4, 2


def operator_main(key_file, minutes, seed, out_path):
    """Runs inside the surface's ROS graph: flies the adversarial operator, writes a summary."""
    import rosgraph
    import rospy
    from surface_teleop.msg import ControllerStatus, TeleopCommand
    from surface_teleop.srv import AuthenticatedAction, AuthenticatedActionRequest

    # rospy reads /use_sim_time once, in init_node: started before roslaunch has set it, the
    # operator stamped its commands on the wall clock while the controller ran on the simulated
    # one, and at a real-time factor of 2 its commands grew 0.5 s staler every second (refused,
    # the soak failed at its first engage).
    master = rosgraph.Master("/soak_operator")
    deadline = time.time() + 60.0
    while True:
        try:
            if master.getParam("/use_sim_time"):
                break
        except Exception:  # the master is not up, or the parameter not set yet
            pass
        if time.time() > deadline:
            raise RuntimeError("no /use_sim_time on the master within 60 s")
        time.sleep(0.2)
    rospy.init_node("soak_operator")
    rng = random.Random(seed)
    signer = Signer(key_file, 1)
    pub = rospy.Publisher("/teleop/command", TeleopCommand, queue_size=100)
    status = {}
    rospy.Subscriber("/surface_controller/status", ControllerStatus,
                     lambda m: status.update(last=m), queue_size=1)
    sequence = [0]
    sent = {}

    def send(kind, v2=0.0, v3=0.0, yaw=0.0, enable=True, mode=1):
        sequence[0] += 1
        m = TeleopCommand(sequence=sequence[0], v_tangential_2=v2, v_tangential_3=v3,
                          yaw_rate=yaw, enable=enable, orientation_mode=mode)
        m.header.stamp = rospy.Time.now()
        pub.publish(signer.sign_command(m))
        sent[kind] = sent.get(kind, 0) + 1

    def act(action):
        rospy.wait_for_service("/surface_controller/authenticated_action", timeout=60.0)
        req = AuthenticatedActionRequest(action=action, stamp=rospy.Time.now())
        return rospy.ServiceProxy("/surface_controller/authenticated_action",
                                  AuthenticatedAction)(signer.sign_action(req))

    def wait(predicate, limit_s, what, keep_sending=True):
        end = rospy.get_time() + limit_s
        rate = rospy.Rate(RATE_HZ)
        while not rospy.is_shutdown():
            s = status.get("last")
            if s is not None and predicate(s):
                return
            if rospy.get_time() > end:
                raise RuntimeError("timed out waiting for " + what)
            if keep_sending:
                send("idle", enable=False)
            rate.sleep()

    wait(lambda s: s.odometry_ok, 120.0, "the controller", keep_sending=False)
    for action, what, predicate in (
            (AuthenticatedActionRequest.TAKEOFF, "take-off", lambda s: s.state == STATE_HOLD),
            (AuthenticatedActionRequest.ENGAGE, "the surface",
             lambda s: s.state == STATE_HOLD and s.on_surface)):
        answer = act(action)
        if not answer.success:
            raise RuntimeError("refused: " + answer.message)
        wait(predicate, 120.0, what)
    start = rospy.get_time()
    rate = rospy.Rate(RATE_HZ)
    while not rospy.is_shutdown() and rospy.get_time() < start + 60.0 * minutes:
        behaviour = rng.choice(["random", "random", "corner", "flapping", "nan", "flood",
                                "link_loss", "release"])
        end = rospy.get_time() + rng.uniform(1.0, 4.0)
        corner = (rng.choice([-1.4, 1.4]) * V_MAX, rng.choice([-1.4, 1.4]) * V_MAX)
        while not rospy.is_shutdown() and rospy.get_time() < end:
            if behaviour == "random":  # at and past full deflection
                send("random", rng.uniform(-1.4, 1.4) * V_MAX, rng.uniform(-1.4, 1.4) * V_MAX,
                     rng.uniform(-0.7, 0.7))
            elif behaviour == "corner":
                send("corner", *corner)
            elif behaviour == "flapping":
                send("flapping", 0.3, 0.3, 0.2, mode=sequence[0] % 2)
            elif behaviour == "nan":
                send("nan", float("nan"), 0.2)
            elif behaviour == "flood":
                for _ in range(8):
                    send("flood", rng.uniform(-1, 1) * V_MAX, rng.uniform(-1, 1) * V_MAX)
            elif behaviour == "release":
                send("release", 0.4, 0.0, enable=False)
            rate.sleep()  # link_loss: nothing sent
    # The intruder finishes its burst meanwhile (the soak says when): then the counts are final.
    open(out_path + ".done", "w").close()
    end = rospy.get_time() + 120.0
    while not rospy.is_shutdown() and not os.path.exists(out_path + ".stop") and \
            rospy.get_time() < end:
        send("idle", enable=False)
        rate.sleep()
    rospy.sleep(1.0)
    s = status.get("last")
    with open(out_path, "w") as f:
        json.dump({"sent": sent, "status": {
            "state": s.state_name, "rejected": s.commands_rejected,
            "bad_tag": s.commands_refused_bad_tag, "unknown_key": s.commands_refused_unknown_key,
            "replay": s.commands_refused_replay, "stale": s.commands_refused_stale,
            "future": s.commands_refused_future, "actions_refused": s.actions_refused}}, f)


def ros_env(port, home):
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOME=home,
               PYTHONUNBUFFERED="1")
    os.makedirs(home, exist_ok=True)
    return env


def exits_beyond(data, band):
    """Times the true distance crossed `band` outwards while the MAV was meant to be on the
    surface (tele-operated, or holding on it)."""
    on = (data["state"] == STATE_TELEOP) | ((data["state"] == STATE_HOLD) & (data["on_surface"] > 0))
    outside = (data["distance_true"] > band) & on
    return int(sum(1 for a, b in zip(outside[:-1], outside[1:]) if b and not a) + int(outside[0]))


def soak_surface(surface, minutes, out_dir, port, seed):
    package = os.path.dirname(HERE)
    run_dir = os.path.join(out_dir, surface)
    os.makedirs(run_dir, exist_ok=True)
    env = ros_env(port, os.path.join(run_dir, "ros_home"))
    key = os.path.join(run_dir, "command_link.key")
    create_key_file(key)
    log = open(os.path.join(run_dir, "launch.log"), "w")
    launch = subprocess.Popen(
        ["roslaunch", "-p", str(port), "surface_teleop", "sim.launch", "scenario:=none",
         "joystick:=false", "surface:=" + surface, "localization:=ground_truth",
         "perception:=false", "output_dir:=" + run_dir, "key_file:=" + key,
         "real_time_factor:=" + os.environ.get("SURFACE_TELEOP_RTF", "1.0"),
         "initial_pose_file:=" + os.path.join(package, "config", "scenarios", surface + ".yaml")],
        env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    attacker = subprocess.Popen(
        [sys.executable, os.path.join(package, "test", "ros", "two_hosts_test.py"), "--attacker"],
        env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=log, text=True,
        start_new_session=True)
    forged = {"sent": 0, "actions": 0}

    def attack_loop():
        while attacker.poll() is None and not stop.is_set():
            attacker.stdin.write("attack\n")
            attacker.stdin.flush()
            done = {}
            while "attack_done" not in done:  # its other output lines are rospy's
                line = attacker.stdout.readline()
                if not line:
                    return
                try:
                    done = json.loads(line)
                except ValueError:
                    continue
            forged["sent"] += sum(done["attack_done"].values())
            forged["actions"] += done["actions"]
            stop.wait(5.0)

    stop = threading.Event()
    summary_path = os.path.join(run_dir, "operator.json")
    for marker in (summary_path + ".done", summary_path + ".stop"):
        if os.path.exists(marker):
            os.unlink(marker)
    operator = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--operator", key,
                                 str(minutes), str(seed), summary_path], env=env,
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    attack_thread = threading.Thread(target=attack_loop, daemon=True)
    attack_thread.start()
    try:
        while operator.poll() is None and not os.path.exists(summary_path + ".done"):
            time.sleep(0.5)
        stop.set()
        attack_thread.join(60.0)
        open(summary_path + ".stop", "w").close()
        operator.wait()
    finally:
        stop.set()
        attack_thread.join(30.0)
        for p in (attacker, launch):
            stop_group(p)
        log.close()
    if operator.returncode != 0:
        raise RuntimeError("the operator failed on the %s (see %s)" % (surface, log.name))
    with open(summary_path) as f:
        result = json.load(f)
    with open(log.name) as f:
        text = f.read()
    data = load_flight(run_dir)
    on = (data["state"] == STATE_TELEOP) | ((data["state"] == STATE_HOLD) & (data["on_surface"] > 0))
    status = result["status"]
    return {
        "surface": surface,
        "max_distance_m": float(data["distance_true"][on].max()),
        "max_outside_bounds_m": float(data["outside_bounds"][on].max()),
        "exits_beyond_10cm": exits_beyond(data, BAND_M),
        "exits_beyond_15cm": exits_beyond(data, WIDE_BAND_M),
        "commands_sent": result["sent"],
        "refused": {k: status[k] for k in ("bad_tag", "unknown_key", "replay", "stale", "future")},
        "rejected_total": status["rejected"],
        "forged_sent": forged["sent"],
        "forged_refused": status["bad_tag"] + status["unknown_key"] + status["replay"],
        "forged_actions_sent": forged["actions"],
        "actions_refused": status["actions_refused"],
        "node_deaths": text.count("process has died"),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("minutes", nargs="?", type=float, default=2.0)
    parser.add_argument("--surfaces", nargs="+", default=["cylinder", "plane", "tunnel"])
    parser.add_argument("--out", default=os.path.join(os.environ.get("ROS_HOME", "/tmp"), "soak"))
    parser.add_argument("--port", type=int, default=11411 + os.getpid() % 500)
    args = parser.parse_args()
    ok = True
    for i, surface in enumerate(args.surfaces):
        r = soak_surface(surface, args.minutes, args.out, args.port + i, seed=i + 1)
        print(json.dumps(r))
        met = (r["exits_beyond_10cm"] == 0 and r["node_deaths"] == 0
               and r["forged_refused"] == r["forged_sent"]
               and r["actions_refused"] == r["forged_actions_sent"])
        ok = ok and met
        print("soak %s: max %.3f m from the surface, %.3f m beyond its bounds, %d exits beyond "
              "10 cm (%d beyond 15 cm), forged %d/%d refused, actions %d/%d refused, %d node "
              "deaths: %s"
              % (surface, r["max_distance_m"], r["max_outside_bounds_m"], r["exits_beyond_10cm"],
                 r["exits_beyond_15cm"],
                 r["forged_refused"], r["forged_sent"], r["actions_refused"],
                 r["forged_actions_sent"], r["node_deaths"], "ok" if met else "TARGET MISSED"))
        sys.stdout.flush()
    return 0 if ok else 1


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--operator":
        operator_main(sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), sys.argv[5])
    else:
        sys.exit(main())
