#!/usr/bin/python3
"""localization_report: how well the MAV knew where it was during a simulated flight.

Reads the trajectories flight_evaluator wrote to a run directory (truth.tum, estimate.tum,
vo.tum in TUM format, estimate.csv with the estimated velocity, flight.csv with the true
velocity) and scores them against the ground truth:

- visual odometry: absolute trajectory error with no alignment (the VO starts at the known
  take-off pose), end-point drift as a share of the distance flown, rotation drift per minute;
- state estimator: position and velocity RMS errors;
- both over time, in localization.png.

When evo (PyPI, installed by `scripts/run setup` in .ws/venv) is there, its APE of the VO and of
the estimate is computed too and its plots are saved (evo_*.png) for a second opinion from a tool
people know. Usable as a module: compute(run_dir) returns the metrics dict (None without VO).

    /usr/bin/python3 scripts/localization_report.py RUN_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

EVO_VENV_BIN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".ws", "venv", "bin")


def load_tum(path):
    """TUM rows (t x y z qx qy qz qw), sorted by time, duplicates dropped; None if empty."""
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None
    rows = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 8:  # a recorder stopped mid-write leaves a partial last line
                rows.append([float(p) for p in parts])
    if not rows:
        return None
    data = np.array(rows)
    _, keep = np.unique(data[:, 0], return_index=True)
    return data[keep]


def quat_to_matrix(q):
    """Rotation matrices of quaternions given as (qx, qy, qz, qw) rows."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
    ], axis=1)


def rotation_angle(r):
    """Angle (rad) of each rotation matrix."""
    c = (np.trace(r, axis1=1, axis2=2) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def truth_at(truth, t):
    """Ground-truth position (interpolated) and orientation (nearest sample) at times t."""
    position = np.stack([np.interp(t, truth[:, 0], truth[:, i]) for i in (1, 2, 3)], axis=1)
    nearest = np.clip(np.searchsorted(truth[:, 0], t), 0, len(truth) - 1)
    earlier = np.clip(nearest - 1, 0, len(truth) - 1)
    pick = np.where(np.abs(truth[earlier, 0] - t) < np.abs(truth[nearest, 0] - t), earlier, nearest)
    return position, quat_to_matrix(truth[pick, 4:8])


def within(truth, t):
    return (t >= truth[0, 0]) & (t <= truth[-1, 0])


def score_trajectory(truth, est):
    """ATE without alignment, end-point drift and rotation drift of an estimated trajectory."""
    est = est[within(truth, est[:, 0])]
    if len(est) < 2:
        return None
    t = est[:, 0]
    p_true, r_true = truth_at(truth, t)
    error = np.linalg.norm(est[:, 1:4] - p_true, axis=1)
    r_est = quat_to_matrix(est[:, 4:8])
    rot_error = rotation_angle(np.einsum("nji,njk->nik", r_true, r_est))
    seg = (truth[:, 0] >= t[0]) & (truth[:, 0] <= t[-1])
    distance = float(np.sum(np.linalg.norm(np.diff(truth[seg, 1:4], axis=0), axis=1)))
    minutes = (t[-1] - t[0]) / 60.0
    return {
        "samples": int(len(t)),
        "duration_s": float(t[-1] - t[0]),
        "distance_flown_m": distance,
        "ate_rmse_m": float(np.sqrt(np.mean(error ** 2))),
        "ate_max_m": float(error.max()),
        "end_error_m": float(error[-1]),
        "end_drift_percent": float(100.0 * error[-1] / distance) if distance > 0.5 else None,
        "rotation_end_error_deg": float(np.degrees(rot_error[-1])),
        "rotation_drift_deg_per_min": float(np.degrees(rot_error[-1]) / minutes) if minutes > 0 else None,
        "rotation_rmse_deg": float(np.degrees(np.sqrt(np.mean(rot_error ** 2)))),
        "_t": t, "_error": error, "_rot_error": rot_error,
    }


def load_estimate_velocity(run_dir):
    path = os.path.join(run_dir, "estimate.csv")
    if not os.path.exists(path):
        return None
    data = np.genfromtxt(path, delimiter=",", names=True, invalid_raise=False)
    if data.size < 2:
        return None
    return data[~np.isnan(data["vz"])]


def velocity_rms(run_dir, window):
    """RMS error of the estimated velocity against the truth's (flight.csv), in the window."""
    est = load_estimate_velocity(run_dir)
    flight = os.path.join(run_dir, "flight.csv")
    if est is None or not os.path.exists(flight):
        return None, None
    truth = np.genfromtxt(flight, delimiter=",", names=True, usecols=(0, 6, 7, 8),
                          invalid_raise=False)
    truth = truth[~np.isnan(truth["vz"])]
    t = est["t"]
    sel = (t >= max(window[0], truth["t"][0])) & (t <= min(window[1], truth["t"][-1]))
    if sel.sum() < 2:
        return None, None
    err = np.stack([est[k][sel] - np.interp(t[sel], truth["t"], truth[k]) for k in ("vx", "vy", "vz")],
                   axis=1)
    return float(np.sqrt(np.mean(np.sum(err ** 2, axis=1)))), (t[sel], np.linalg.norm(err, axis=1))


def write_tum(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write("%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n" % tuple(r))


def run_evo(run_dir, name, truth, est):
    """evo's APE (translation, no alignment) of NAME.tum against truth.tum, with its plot.
    It reads copies of the complete rows: the recorder may still be writing the files."""
    evo = os.path.join(EVO_VENV_BIN, "evo_ape")
    if not os.path.exists(evo):
        evo = shutil.which("evo_ape")
    if not evo:
        return None
    zip_path = os.path.join(run_dir, "evo_%s.zip" % name)
    if os.path.exists(zip_path):
        os.remove(zip_path)
    scratch = tempfile.mkdtemp(prefix="evo_")
    write_tum(os.path.join(scratch, "truth.tum"), truth)
    write_tum(os.path.join(scratch, name + ".tum"), est)
    cmd = [evo, "tum", os.path.join(scratch, "truth.tum"), os.path.join(scratch, name + ".tum"),
           "--pose_relation", "trans_part", "--t_max_diff", "0.006", "--plot_mode", "xyz",
           "--save_plot", os.path.join(run_dir, "evo_%s.png" % name), "--save_results", zip_path,
           "--no_warnings"]
    env = dict(os.environ, MPLBACKEND="Agg")
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    except (OSError, subprocess.TimeoutExpired) as err:
        return {"error": str(err)}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    stats = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] in ("max", "mean", "median", "min", "rmse", "sse", "std"):
            stats[parts[0]] = float(parts[1])
    if out.returncode != 0 or "rmse" not in stats:
        return {"error": (out.stderr or out.stdout).strip().splitlines()[-1:] or ["evo failed"]}
    return stats


def compute(run_dir, window=None):
    truth = load_tum(os.path.join(run_dir, "truth.tum"))
    if truth is None:
        return None
    window = window or (truth[0, 0], truth[-1, 0])
    # Each file read once: the scores use the mission window, evo and the rate the whole file.
    trajectories = {name: load_tum(os.path.join(run_dir, name + ".tum")) for name in ("vo", "estimate")}
    result = {}
    for name, est in trajectories.items():
        if est is None:
            continue
        est = est[(est[:, 0] >= window[0]) & (est[:, 0] <= window[1])]
        score = score_trajectory(truth, est) if len(est) else None
        if score is not None:
            result[name] = score
    if "vo" not in result:
        return None
    v_rms, v_series = velocity_rms(run_dir, window)
    if "estimate" in result:
        result["estimate"]["velocity_rms_mps"] = v_rms
        result["estimate"]["_velocity"] = v_series
        result["estimate"]["position_rms_m"] = result["estimate"]["ate_rmse_m"]
    vo = trajectories["vo"]
    if len(vo) > 2:
        gaps = np.diff(vo[:, 0])
        result["vo"]["rate_hz"] = float(1.0 / np.median(gaps))
        result["vo"]["longest_gap_s"] = float(gaps.max())
    for name in result:
        result[name]["evo_ape"] = run_evo(run_dir, name, truth, trajectories[name])
    return result


def public(metrics):
    """The metrics without the time series (for JSON)."""
    if metrics is None:
        return None
    return {k: {kk: vv for kk, vv in v.items() if not kk.startswith("_")} for k, v in metrics.items()}


def plot(run_dir, metrics, t0=0.0):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True)
    for name, colour in (("vo", "tab:purple"), ("estimate", "tab:green")):
        if name not in metrics:
            continue
        m = metrics[name]
        label = "VO" if name == "vo" else "estimator"
        axes[0].plot(m["_t"] - t0, 100 * m["_error"], color=colour, lw=0.8,
                     label="%s (RMS %.1f cm)" % (label, 100 * m["ate_rmse_m"]))
        axes[1].plot(m["_t"] - t0, np.degrees(m["_rot_error"]), color=colour, lw=0.8, label=label)
    est = metrics.get("estimate", {})
    if est.get("_velocity"):
        t, e = est["_velocity"]
        axes[2].plot(t - t0, 100 * e, color="tab:green", lw=0.6,
                     label="estimator (RMS %.1f cm/s)" % (100 * est["velocity_rms_mps"]))
    axes[0].set_ylabel("position error (cm)")
    axes[1].set_ylabel("orientation error (deg)")
    axes[2].set_ylabel("velocity error (cm/s)")
    axes[2].set_xlabel("mission time (s)")
    axes[0].set_title("localization against ground truth (no alignment)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "localization.png"), dpi=110)
    plt.close(fig)


def markdown(metrics):
    if metrics is None:
        return ""
    vo, est = metrics["vo"], metrics.get("estimate", {})

    def fmt(value, pattern, scale=1.0):
        return "-" if value is None else pattern % (scale * value)

    def evo_rmse(m):
        return fmt((m.get("evo_ape") or {}).get("rmse"), "%.1f cm", 100.0)

    lines = ["### Localization (against ground truth, no alignment)", "",
             "| | VO (`/vo/odometry`) | estimator (`/state/odometry`) |", "|---|---|---|",
             "| position RMS (ATE) | %s | %s |" % (fmt(vo["ate_rmse_m"], "%.1f cm", 100.0),
                                                  fmt(est.get("ate_rmse_m"), "%.1f cm", 100.0)),
             "| max position error | %s | %s |" % (fmt(vo["ate_max_m"], "%.1f cm", 100.0),
                                                    fmt(est.get("ate_max_m"), "%.1f cm", 100.0)),
             "| end-point drift (of %.0f m flown) | %s | - |" % (vo["distance_flown_m"],
                                                                  fmt(vo["end_drift_percent"], "%.2f %%")),
             "| rotation drift | %s | - |" % fmt(vo["rotation_drift_deg_per_min"], "%.2f deg/min"),
             "| velocity RMS | - | %s |" % fmt(est.get("velocity_rms_mps"), "%.1f cm/s", 100.0),
             "| rate, longest gap | %.1f Hz, %.2f s | - |" % (vo.get("rate_hz", 0.0),
                                                               vo.get("longest_gap_s", 0.0)),
             "| evo_ape RMSE (translation, whole flight) | %s | %s |" % (evo_rmse(vo), evo_rmse(est))]
    lines += ["", "![localization](localization.png)", ""]
    if "rmse" in (vo.get("evo_ape") or {}):
        lines += ["![evo APE of the VO](evo_vo_raw.png)", "", "![evo: the VO trajectory coloured by its error](evo_vo_map.png)", ""]
    return "\n".join(lines)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    metrics = compute(sys.argv[1])
    if metrics is None:
        print("no VO trajectory in %s" % sys.argv[1])
        return 1
    plot(sys.argv[1], metrics, metrics["vo"]["_t"][0])
    print(json.dumps(public(metrics), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
