#!/usr/bin/python3
"""flight_report: the paper's indicators (Section IV) and the plots of its Figures 9-11.

Reads a run directory written by flight_evaluator and scripted_operator (flight.csv,
outline.csv, surface.json, crossings.csv, timeline.json, and the trajectories truth.tum /
estimate.tum / vo.tum) and writes
metrics.json, indicators.png, trajectory.png, localization.png (when the MAV flew on visual
odometry) and summary.md there. Usable as a module: compute_metrics(run_dir) returns the
metrics dict.

    /usr/bin/python3 scripts/flight_report.py RUN_DIR [--title TITLE]
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

import localization_report

# Paper, Section IV (real flights): share of time under 5 cm and 10 cm.
PAPER = {
    "cylinder": {"under_5cm": 0.80, "under_10cm": 0.995},
    "plane": {"under_5cm": 0.90, "under_10cm": 0.998},
    "tunnel": {"under_5cm": 0.66, "under_10cm": 0.88, "transition_overshoot_m": 0.40},
}
STATE_TELEOP = 4
STATE_HOLD = 2
INPUT_NONE, INPUT_HORIZONTAL, INPUT_VERTICAL, INPUT_MIXED = 0, 1, 2, 3
INPUT_COLOURS = {INPUT_HORIZONTAL: "#c8f0c8", INPUT_VERTICAL: "#fff3b0", INPUT_MIXED: "#c8dcff"}
INPUT_NAMES = {INPUT_HORIZONTAL: "horizontal input", INPUT_VERTICAL: "vertical input",
               INPUT_MIXED: "mixed input"}
# With the tunnel mapping e2 runs along the axis and e3 around the section.
TUNNEL_INPUT_NAMES = {INPUT_HORIZONTAL: "input along the axis", INPUT_VERTICAL: "input around the section",
                      INPUT_MIXED: "mixed input"}


def load_flight(run_dir):
    path = os.path.join(run_dir, "flight.csv")
    with open(path) as f:
        # A recorder stopped mid-write leaves a partial last line: keep complete rows only.
        rows = [r for r in csv.DictReader(f) if None not in r.values() and "" not in
                [r[k] for k in r if k != "active_edges"]]
    if not rows:
        raise ValueError("%s has no samples" % path)
    numeric = [k for k in rows[0] if k != "active_edges"]
    data = {k: np.array([float(r[k]) for r in rows]) for k in numeric}
    data["active_edges"] = [r["active_edges"] for r in rows]
    return data


def load_timeline(run_dir):
    path = os.path.join(run_dir, "timeline.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def load_surface(run_dir):
    """The surface as the evaluator read it (its type decides the tunnel's plots and indicators)."""
    path = os.path.join(run_dir, "surface.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def load_crossings(run_dir):
    """The tunnel's plane crossings, each counted once by the evaluator (start_s, from, to)."""
    path = os.path.join(run_dir, "crossings.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f) if None not in r.values()]


def distance_shares(d, w):
    total = w.sum()
    if total <= 0.0:
        return {"under_5cm": float("nan"), "under_10cm": float("nan"), "max_m": float("nan"), "time_s": 0.0}
    return {"under_5cm": float(w[d < 0.05].sum() / total), "under_10cm": float(w[d < 0.10].sum() / total),
            "max_m": float(d.max()), "time_s": float(total)}


def mission_window(data, timeline):
    """Mission time: the scripted segments when known, else the time spent on the surface."""
    t = data["t"]
    if timeline:
        phases = {p["name"]: p["t"] for p in timeline.get("phases", [])}
        if "segments" in phases:
            return phases["segments"], phases.get("done", t[-1])
    on_surface = (data["state"] == STATE_TELEOP) | ((data["state"] == STATE_HOLD) & (data["on_surface"] > 0))
    if not on_surface.any():
        raise ValueError("the MAV never reached the surface")
    idx = np.flatnonzero(on_surface)
    return t[idx[0]], t[idx[-1]]


def input_type(v2, v3):
    """Kind of operator input per sample (on vertical surfaces e2 is horizontal, e3 vertical)."""
    h, v = np.abs(v2) > 1e-6, np.abs(v3) > 1e-6
    kind = np.full(len(v2), INPUT_NONE)
    kind[h & ~v] = INPUT_HORIZONTAL
    kind[~h & v] = INPUT_VERTICAL
    kind[h & v] = INPUT_MIXED
    return kind


def weights(t):
    """Each sample stands for the time until the next one (robust to uneven rates)."""
    dt = np.diff(t, append=t[-1])
    if len(t) > 1:
        dt[-1] = np.median(np.diff(t))
    return np.clip(dt, 0.0, 0.5)


def rising_edges(mask, t, min_gap_s=0.5):
    """Counts activations: a start of `mask` after at least min_gap_s without it."""
    count, last_end = 0, -math.inf
    for i in range(len(mask)):
        if mask[i]:
            if (i == 0 or not mask[i - 1]) and t[i] - last_end >= min_gap_s:
                count += 1
            last_end = t[i]
    return count


def compute_metrics(run_dir, scenario=None):
    data = load_flight(run_dir)
    timeline = load_timeline(run_dir)
    scenario = scenario or (timeline or {}).get("scenario", "unknown")
    t0, t1 = mission_window(data, timeline)
    sel = (data["t"] >= t0) & (data["t"] <= t1)
    if sel.sum() < 10:
        raise ValueError("fewer than 10 samples in the mission window")
    t = data["t"][sel]
    w = weights(t)
    total = w.sum()
    d = data["distance_true"][sel]
    v_ref_h = np.stack([data["v_des_x"][sel], data["v_des_y"][sel]], axis=1)
    v_h = np.stack([data["vx"][sel], data["vy"][sel]], axis=1)
    horizontal_error = np.linalg.norm(v_ref_h - v_h, axis=1)
    vertical_error = np.abs(data["v_des_z"][sel] - data["vz"][sel])
    edges = [data["active_edges"][i] for i in np.flatnonzero(sel)]
    fence = np.array([bool(e) for e in edges])
    surface = load_surface(run_dir)
    state = data["state"][sel]
    moving = (state == STATE_TELEOP) & (input_type(data["v_op2"][sel], data["v_op3"][sel]) != INPUT_NONE)
    metrics = {
        "scenario": scenario,
        "surface_type": surface.get("type", scenario),
        "mission_time_s": float(t[-1] - t[0]),
        "samples": int(sel.sum()),
        "distance": {
            "under_5cm": float(w[d < 0.05].sum() / total),
            "under_10cm": float(w[d < 0.10].sum() / total),
            "p95_m": float(np.percentile(d, 95)),
            "max_m": float(d.max()),
            "mean_m": float(np.average(d, weights=w)),
            "max_outside_bounds_m": float(data["outside_bounds"][sel].max()),
        },
        # Holds and spins in place are easy samples: the share while the operator moves the MAV.
        "distance_teleop_input": distance_shares(d[moving], w[moving]),
        # What the paper could plot: the distance the controller computed from its own estimate.
        "distance_from_estimate": {
            "under_5cm": float(w[np.abs(data["distance_estimated"][sel]) < 0.05].sum() / total),
            "under_10cm": float(w[np.abs(data["distance_estimated"][sel]) < 0.10].sum() / total),
            "max_m": float(np.nanmax(np.abs(data["distance_estimated"][sel]))),
        },
        "velocity_tracking": {
            "horizontal_rms_mps": float(math.sqrt(np.average(horizontal_error ** 2, weights=w))),
            "vertical_rms_mps": float(math.sqrt(np.average(vertical_error ** 2, weights=w))),
            "horizontal_max_mps": float(horizontal_error.max()),
            "vertical_max_mps": float(vertical_error.max()),
        },
        "fence_activations": rising_edges(fence, t),
        "fence_time_share": float(w[fence].sum() / total),
        "teleop_time_share": float(w[data["state"][sel] == STATE_TELEOP].sum() / total),
    }
    if "wall_t" in data:
        wall = data["wall_t"][sel]
        age = data["status_age"][sel]
        metrics["loop"] = {
            # Sim time over wall time: what the machine kept, to hold against what was asked.
            "real_time_factor_achieved": float((t[-1] - t[0]) / max(wall[-1] - wall[0], 1e-9)),
            # Ground-truth stamp minus the controller's latest status stamp: grows when the
            # controller cannot keep up with the simulated clock.
            "status_age_p99_s": float(np.percentile(age, 99)),
            "status_age_max_s": float(age.max()),
        }
    subplane = data["subplane"][sel]
    if metrics["surface_type"] == "tunnel" or (subplane >= 0).any():
        crossings = load_crossings(run_dir)
        if crossings is None:
            raise ValueError("%s has no crossings.csv (flight_evaluator writes it)" % run_dir)
        starts = [c["start_s"] for c in crossings if t0 <= c["start_s"] <= t1]
        overshoots = [float(d[(t >= c - 1.0) & (t <= c + 3.0)].max()) for c in starts]
        metrics["transitions"] = {
            "count": len(starts),
            # Every change of the controller's active sub-plane, flickers included.
            "subplane_switches": int(np.count_nonzero(np.diff(subplane) != 0)),
            "max_overshoot_m": float(max(overshoots)) if overshoots else 0.0,
            "mean_overshoot_m": float(np.mean(overshoots)) if overshoots else 0.0,
        }
    if scenario in PAPER:
        metrics["paper"] = PAPER[scenario]
    localization = localization_report.compute(run_dir, (t0, t1))
    if localization is not None:
        metrics["localization"] = localization_report.public(localization)
        metrics["_localization"] = localization
    return metrics


def public(metrics):
    """The metrics without the time series kept for the plots (for metrics.json)."""
    return {k: v for k, v in metrics.items() if not k.startswith("_")}


def plot(run_dir, metrics, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    data = load_flight(run_dir)
    timeline = load_timeline(run_dir)
    t0, t1 = mission_window(data, timeline)
    sel = (data["t"] >= t0) & (data["t"] <= t1)
    t = data["t"][sel] - t0
    tunnel = metrics["surface_type"] == "tunnel"
    kind = input_type(data["v_op2"][sel], data["v_op3"][sel])

    fig, axes = plt.subplots(3, 1, figsize=(11, 8.5), sharex=True)
    for ax in axes:
        start = 0
        for i in range(1, len(t) + 1):
            if i == len(t) or kind[i] != kind[start]:
                if kind[start] in INPUT_COLOURS:
                    ax.axvspan(t[start], t[i - 1], color=INPUT_COLOURS[kind[start]], lw=0)
                start = i
    axes[0].plot(t, 100 * data["distance_true"][sel], "k", lw=0.8, label="distance (truth)")
    if "_localization" in metrics:
        axes[0].plot(t, 100 * np.abs(data["distance_estimated"][sel]), color="tab:purple", lw=0.6,
                     alpha=0.8, label="distance (from the estimate)")
    axes[0].axhline(5, color="tab:orange", ls="--", lw=0.8, label="5 cm")
    axes[0].axhline(10, color="tab:red", ls="--", lw=0.8, label="10 cm")
    axes[0].set_ylabel("distance to surface (cm)")
    dist = metrics["distance"]
    axes[0].set_title("%s: %.1f %% of time < 5 cm, %.1f %% < 10 cm, max %.1f cm"
                      % (title, 100 * dist["under_5cm"], 100 * dist["under_10cm"], 100 * dist["max_m"]))
    vh_ref = np.hypot(data["v_des_x"][sel], data["v_des_y"][sel])
    vh = np.hypot(data["vx"][sel], data["vy"][sel])
    axes[1].plot(t, vh_ref, "tab:blue", lw=1.0, label="reference")
    axes[1].plot(t, vh, "k", lw=0.7, label="measured (truth)")
    axes[1].set_ylabel("horizontal speed (m/s)")
    axes[2].plot(t, data["v_des_z"][sel], "tab:blue", lw=1.0, label="reference")
    axes[2].plot(t, data["vz"][sel], "k", lw=0.7, label="measured (truth)")
    axes[2].set_ylabel("vertical speed (m/s)")
    axes[2].set_xlabel("mission time (s)")
    names = TUNNEL_INPUT_NAMES if tunnel else INPUT_NAMES
    handles = [Patch(color=c, label=names[k]) for k, c in INPUT_COLOURS.items()]
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].legend(handles=axes[1].get_legend_handles_labels()[0] + handles, loc="upper right", fontsize=8)
    axes[2].legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "indicators.png"), dpi=110)
    plt.close(fig)

    outline, section_outline = [], []
    with open(os.path.join(run_dir, "outline.csv")) as f:
        for r in csv.DictReader(f):
            outline.append(([float(r["x0"]), float(r["x1"])], [float(r["y0"]), float(r["y1"])],
                            [float(r["z0"]), float(r["z1"])], r["outer"] == "1"))
            if "l0" in r:
                section_outline.append(([float(r["l0"]), float(r["l1"])], [float(r["h0"]), float(r["h1"])]))
    x, y, z = data["x"][sel], data["y"][sel], data["z"][sel]
    fig = plt.figure(figsize=(12, 5.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for xs, ys, zs, outer in outline:
        ax.plot(xs, ys, zs, color="tab:blue" if outer else "lightsteelblue", lw=1.0 if outer else 0.6)
    ax.plot(x, y, z, "k", lw=0.8, label="flown (truth)")
    ax.plot(data["xi_des_x"][sel], data["xi_des_y"][sel], data["xi_des_z"][sel], color="tab:green",
            lw=0.6, alpha=0.7, label="reference xi_des")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("trajectory on the virtual %s" % metrics["surface_type"])
    ax2 = fig.add_subplot(1, 2, 2)
    if tunnel:
        # In the tunnel's own frame (flight_evaluator's lateral and height), whatever its axis;
        # looking along u_axis the right side is on the right.
        ax2.plot(-data["lateral"][sel], data["height"][sel], "k", lw=0.6)
        for ls, hs in section_outline:
            ax2.plot([-l for l in ls], hs, color="tab:blue", lw=0.8)
        ax2.set_xlabel("across the axis, towards the right side (m)")
        ax2.set_ylabel("height above the tunnel's base (m)")
        ax2.set_title("section view (looking along the axis)")
    else:
        ax2.plot(x, y, "k", lw=0.6)
        for xs, ys, zs, outer in outline:
            ax2.plot(xs, ys, color="tab:blue", lw=0.8)
        ax2.set_xlabel("x (m)")
        ax2.set_ylabel("y (m)")
        ax2.set_title("top view")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "trajectory.png"), dpi=110)
    plt.close(fig)
    if "_localization" in metrics:
        localization_report.plot(run_dir, metrics["_localization"], t0)


def summary_markdown(metrics, title):
    d = metrics["distance"]
    v = metrics["velocity_tracking"]
    paper = metrics.get("paper", {})
    rows = [
        ("time under 5 cm", "%.1f %%" % (100 * d["under_5cm"]),
         "%.1f %%" % (100 * paper["under_5cm"]) if "under_5cm" in paper else "-"),
        ("time under 10 cm", "%.1f %%" % (100 * d["under_10cm"]),
         "%.1f %%" % (100 * paper["under_10cm"]) if "under_10cm" in paper else "-"),
        ("time under 5 / 10 cm while the operator moves the MAV",
         "%.1f %% / %.1f %%" % (100 * metrics["distance_teleop_input"]["under_5cm"],
                                100 * metrics["distance_teleop_input"]["under_10cm"]), "-"),
        ("95th percentile distance", "%.1f cm" % (100 * d["p95_m"]), "-"),
        ("max distance", "%.1f cm" % (100 * d["max_m"]), "-"),
        ("max excursion beyond the bounds", "%.1f cm" % (100 * d["max_outside_bounds_m"]), "-"),
        ("horizontal velocity RMS error", "%.3f m/s" % v["horizontal_rms_mps"], "-"),
        ("vertical velocity RMS error", "%.3f m/s" % v["vertical_rms_mps"], "-"),
        ("fence activations", "%d" % metrics["fence_activations"], "-"),
    ]
    if "transitions" in metrics:
        rows.append(("plane transitions (each counted once; sub-plane switches)",
                     "%d (%d)" % (metrics["transitions"]["count"], metrics["transitions"]["subplane_switches"]), "-"))
        rows.append(("max overshoot at a transition", "%.1f cm" % (100 * metrics["transitions"]["max_overshoot_m"]),
                     "%.0f cm" % (100 * paper["transition_overshoot_m"]) if "transition_overshoot_m" in paper else "-"))
    if "localization" in metrics:
        e = metrics["distance_from_estimate"]
        rows.insert(2, ("time under 5 / 10 cm from the estimate (what the paper plotted)",
                        "%.1f %% / %.1f %%" % (100 * e["under_5cm"], 100 * e["under_10cm"]), "-"))
    pace = ""
    if "loop" in metrics:
        pace = " Real-time factor achieved %.2f." % metrics["loop"]["real_time_factor_achieved"]
    lines = ["## %s" % title, "",
             "Mission time %.0f s (simulation, distances from ground truth).%s" % (metrics["mission_time_s"], pace), "",
             "| indicator | this run | paper (real flight) |", "|---|---|---|"]
    lines += ["| %s | %s | %s |" % r for r in rows]
    lines += ["", "![indicators](indicators.png)", "", "![trajectory](trajectory.png)", ""]
    if "localization" in metrics:
        lines += [localization_report.markdown(metrics["localization"])]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--title", default=None)
    parser.add_argument("--scenario", default=None)
    args = parser.parse_args()
    metrics = compute_metrics(args.run_dir, args.scenario)
    title = args.title or metrics["scenario"]
    with open(os.path.join(args.run_dir, "metrics.json"), "w") as f:
        json.dump(public(metrics), f, indent=2)
    plot(args.run_dir, metrics, title)
    with open(os.path.join(args.run_dir, "summary.md"), "w") as f:
        f.write(summary_markdown(metrics, title))
    d = metrics["distance"]
    m = metrics["distance_teleop_input"]
    print("%s: %.1f %% < 5 cm, %.1f %% < 10 cm (moving: %.1f %% / %.1f %%), p95 %.1f cm, max %.1f cm, "
          "%d fence activations" % (title, 100 * d["under_5cm"], 100 * d["under_10cm"], 100 * m["under_5cm"],
                                    100 * m["under_10cm"], 100 * d["p95_m"], 100 * d["max_m"],
                                    metrics["fence_activations"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
