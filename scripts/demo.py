#!/usr/bin/python3
"""The demo: flies the pillar (cylinder) inspection mission in simulation with the scripted
operator, headless, and writes a report (the paper's Figures 9-11 and a summary) under report/.

    scripts/run demo [--scenario cylinder|plane|tunnel|all] [--localization vo|ground_truth]
                     [--real-time-factor R]

By default the MAV flies on what it sees: stereo visual odometry fused with the IMU and the
height sensors by the state estimator, with stereo depth running, at real time (1.0; the
camera is rendered at 20 Hz of sim time). The cylinder mission then starts on the ground facing
the pillar: the cylinder_detector proposes it, the scripted operator accepts it (the panel's
Accept), the MAV takes off and inspects the accepted surface while tsdf_mapper maps it; the
report adds the detection error, the map's accuracy and a picture of the mesh.
--localization ground_truth flies on the simulator's truth with nothing rendered, at 2x by
default, around the given surface.
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flight_report  # noqa: E402
from process_group import stop_group  # noqa: E402

SCENARIOS = ("cylinder", "plane", "tunnel")
TITLES = {"cylinder": "Cylinder: pillar inspection", "plane": "Plane: storage area under a mezzanine",
          "tunnel": "Tunnel: train from above and the sides"}


def phases(run_dir):
    try:
        with open(os.path.join(run_dir, "timeline.json")) as f:
            return [p["name"] for p in json.load(f).get("phases", [])]
    except (OSError, ValueError):
        return []


def fly(scenario, run_dir, localization, rtf, timeout_s):
    os.makedirs(run_dir, exist_ok=True)
    for name in os.listdir(run_dir):
        if name in ("flight.csv", "timeline.json", "metrics.json", "truth.tum", "estimate.tum", "vo.tum",
                    "estimate.csv", "localization.png", "detection.json", "map_accuracy.json",
                    "mesh.png") or name.startswith("tsdf_map_"):
            os.remove(os.path.join(run_dir, name))
    log = open(os.path.join(run_dir, "launch.log"), "w")
    cmd = ["roslaunch", "surface_teleop", "sim.launch", "scenario:=" + scenario,
           "output_dir:=" + run_dir, "real_time_factor:=%g" % rtf, "localization:=" + localization,
           "perception:=%s" % ("true" if localization == "vo" else "false")]
    print("[demo] %s: %s" % (scenario, " ".join(cmd)), flush=True)
    launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    seen, start = [], time.time()
    try:
        while True:
            time.sleep(1.0)
            now = phases(run_dir)
            for p in now[len(seen):]:
                print("[demo] %5.0f s  %s" % (time.time() - start, p), flush=True)
            seen = now
            if "landed" in seen or any(p.startswith("failed") for p in seen):
                break
            if launch.poll() is not None:
                raise RuntimeError("roslaunch exited early (code %s): see %s/launch.log"
                                   % (launch.returncode, run_dir))
            if time.time() - start > timeout_s:
                raise RuntimeError("the mission did not end within %.0f s" % timeout_s)
    finally:
        stop_group(launch, grace_s=20.0)
        log.close()
    failed = [p for p in seen if p.startswith("failed")]
    if failed:
        raise RuntimeError(failed[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workspace", required=True)
    parser.add_argument("--report", required=True)
    parser.add_argument("--scenario", default="cylinder", choices=SCENARIOS + ("all",))
    parser.add_argument("--localization", default="vo", choices=("vo", "ground_truth"))
    parser.add_argument("--real-time-factor", type=float, default=None,
                        help="simulated seconds per wall second (default 1 with vo, 2 with "
                             "ground_truth; lower it on a slow machine)")
    parser.add_argument("--timeout", type=float, default=900.0, help="wall seconds per mission")
    args = parser.parse_args()
    scenarios = SCENARIOS if args.scenario == "all" else (args.scenario,)
    rtf = args.real_time_factor or (1.0 if args.localization == "vo" else 2.0)
    where = ("localization by stereo visual odometry fused with the IMU and the height sensors "
             "(stereo_odometry + state_estimator), stereo depth running" if args.localization == "vo"
             else "localization from ground truth through 1 cm noise and 50 ms latency")
    sections = ["# surface_teleop demo report", "",
                "Simulated DJI Matrice 100 (m100_sim with turbulence, gusts and a payload imbalance), "
                "%s, the scripted operator of config/scenarios/, real-time factor %g. Indicators "
                "from ground truth; the paper's numbers are from its real flights (ETFA 2020, "
                "Section IV)." % (where, rtf), ""]
    status = 0
    for scenario in scenarios:
        run_dir = os.path.join(os.path.abspath(args.report), scenario)
        try:
            fly(scenario, run_dir, args.localization, rtf, args.timeout)
            metrics = flight_report.compute_metrics(run_dir, scenario)
        except (RuntimeError, ValueError, OSError) as err:
            print("[demo] %s failed: %s" % (scenario, err), file=sys.stderr)
            sections += ["## %s" % TITLES[scenario], "", "**failed**: %s" % err, ""]
            status = 1
            continue
        with open(os.path.join(run_dir, "metrics.json"), "w") as f:
            json.dump(flight_report.public(metrics), f, indent=2)
        flight_report.plot(run_dir, metrics, TITLES[scenario])
        summary = flight_report.summary_markdown(metrics, TITLES[scenario])
        with open(os.path.join(run_dir, "summary.md"), "w") as f:
            f.write(summary)
        sections.append(summary.replace("](", "](%s/" % scenario))
        d = metrics["distance"]
        print("[demo] %s: %.1f %% of time < 5 cm, %.1f %% < 10 cm, max %.1f cm (paper: %.1f %%, %.1f %%)"
              % (scenario, 100 * d["under_5cm"], 100 * d["under_10cm"], 100 * d["max_m"],
                 100 * metrics["paper"]["under_5cm"], 100 * metrics["paper"]["under_10cm"]), flush=True)
    with open(os.path.join(args.report, "index.md"), "w") as f:
        f.write("\n".join(sections))
    return status


if __name__ == "__main__":
    sys.exit(main())
