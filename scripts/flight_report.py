#!/usr/bin/python3
"""flight_report: the paper's indicators (Section IV) and the plots of its Figures 9-11.

Reads a run directory written by flight_evaluator and scripted_operator (flight.csv,
outline.csv, surface.json, crossings.csv, timeline.json, and the trajectories truth.tum /
estimate.tum / vo.tum) and writes
metrics.json, indicators.png, trajectory.png, localization.png (when the MAV flew on visual
odometry) and summary.md there. A mission from the ground (detection.json: the candidate the
operator accepted) adds the detection error, the distance to the accepted surface, and, with the
map tsdf_mapper saved, the map's accuracy (map_accuracy.json) and mesh.png. Usable as a module:
compute_metrics(run_dir) returns the metrics dict.

    /usr/bin/python3 scripts/flight_report.py RUN_DIR [--title TITLE] [--scene FILE]
"""
import argparse
import csv
import json
import math
import os
import subprocess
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


def load_run_json(run_dir, name, missing=None):
    """A JSON file the run wrote (name in run_dir), or `missing` when the run has none."""
    path = os.path.join(run_dir, name)
    if not os.path.exists(path):
        return missing
    with open(path) as f:
        return json.load(f)


def load_timeline(run_dir):
    return load_run_json(run_dir, "timeline.json")


def load_surface(run_dir):
    """The surface as the evaluator read it (its type decides the tunnel's plots and indicators)."""
    return load_run_json(run_dir, "surface.json", {})


def load_crossings(run_dir):
    """The tunnel's plane crossings, each counted once by the evaluator (start_s, from, to)."""
    path = os.path.join(run_dir, "crossings.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f) if None not in r.values()]


def distance_shares(d, w):
    """Shares of the time (weights w) under 5 and 10 cm, p95, max and mean of d, over time_s."""
    total = w.sum()
    if total <= 0.0:
        return {"under_5cm": float("nan"), "under_10cm": float("nan"), "p95_m": float("nan"),
                "max_m": float("nan"), "mean_m": float("nan"), "time_s": 0.0}
    return {"under_5cm": float(w[d < 0.05].sum() / total), "under_10cm": float(w[d < 0.10].sum() / total),
            "p95_m": float(np.percentile(d, 95)), "max_m": float(d.max()),
            "mean_m": float(np.average(d, weights=w)), "time_s": float(total)}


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


# --- the mission from the ground: the detected surface and the map -------------------------
PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SCENE = os.path.join(PACKAGE_DIR, "config", "scenes", "warehouse.yaml")


def load_detection(run_dir):
    """The scripted operator's record of the accepted candidate, or None (surface given)."""
    return load_run_json(run_dir, "detection.json")


def cylinder_bounds_excess(z, surface):
    """How far beyond a virtual cylinder's height range (doc/surfaces.md), 0 inside."""
    h = z - surface["point"][2]
    return np.maximum(0.0, np.maximum(-h, h - surface["height"]))


def cylinder_distance(x, y, z, surface):
    """Distance to a virtual cylinder: radial, and beyond its height range."""
    px, py, _ = surface["point"]
    rho = np.hypot(x - px, y - py)
    return np.hypot(rho - surface["radius"], cylinder_bounds_excess(z, surface))


def plane_frame(surface):
    """A virtual plane's centre, in-plane axes and normal u1 x u2 (doc/surfaces.md)."""
    point = np.asarray(surface["point"], float)
    u1 = np.asarray(surface["u1"], float)
    u2 = np.asarray(surface["u2"], float)
    u1, u2 = u1 / np.linalg.norm(u1), u2 / np.linalg.norm(u2)
    normal = np.cross(u1, u2)
    return point, u1, u2, normal / np.linalg.norm(normal)


def plane_bounds_excess(x, y, z, surface):
    """How far beyond a virtual plane's rectangle, in its plane (0 inside)."""
    point, u1, u2, _ = plane_frame(surface)
    rel = np.stack([x, y, z], axis=1) - point
    e1 = np.maximum(0.0, np.abs(rel @ u1) - surface["width1"] / 2.0)
    e2 = np.maximum(0.0, np.abs(rel @ u2) - surface["width2"] / 2.0)
    return np.hypot(e1, e2)


def plane_distance(x, y, z, surface):
    """Distance to a virtual plane: along its normal, and beyond its rectangle."""
    point, _, _, normal = plane_frame(surface)
    across = (np.stack([x, y, z], axis=1) - point) @ normal
    return np.hypot(across, plane_bounds_excess(x, y, z, surface))


def surface_distance(x, y, z, surface):
    """The distance to an accepted surface (a cylinder or a plane: what the detector proposes)."""
    if surface["type"] == "cylinder":
        return cylinder_distance(x, y, z, surface), cylinder_bounds_excess(z, surface)
    return plane_distance(x, y, z, surface), plane_bounds_excess(x, y, z, surface)


def map_accuracy_tool():
    from catkin.find_in_workspaces import find_in_workspaces
    found = find_in_workspaces(search_dirs=["libexec"], project="surface_teleop", path="map_accuracy",
                               first_match_only=True)
    if not found:
        raise OSError("map_accuracy is not built (cmake/mapping.cmake)")
    return found[0]


def saved_mesh(run_dir, timeline):
    """The PLY tsdf_mapper's ~save_map wrote (its answer is in the timeline), or None."""
    message = (timeline or {}).get("map", "")
    if ".ply" not in message:
        return None
    path = message[:message.index(".ply") + 4]
    return path if os.path.exists(path) else None


# The inspected structure of each mission: the name prefix of its objects in the scene
# (config/scenes/warehouse.yaml), for the map's coverage of it.
INSPECTED = {"cylinder": "pillar", "plane": "mezzanine", "tunnel": "wagon"}


def structure_and_map(run_dir, timeline, scene, origin, structure="pillar"):
    """Runs tools/map_accuracy (cached in map_accuracy.json): the structure's true axis and
    radius, and with a saved mesh the vertex RMS to the true scene and the coverage of the
    structure seen within 5 cm."""
    cache = os.path.join(run_dir, "map_accuracy.json")
    ply = saved_mesh(run_dir, timeline)
    if os.path.exists(cache) and (ply is None or os.path.getmtime(cache) >= os.path.getmtime(ply)):
        with open(cache) as f:
            cached = json.load(f)
        if cached.get("structure") == structure:
            return cached
    cmd = [map_accuracy_tool(), "--scene", scene, "--origin", origin, "--structure", structure]
    if ply:
        cmd += ["--ply", ply, "--trajectory", os.path.join(run_dir, "truth.tum")]
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=600)
    if done.returncode != 0:
        raise ValueError(done.stderr.strip() or "map_accuracy failed")
    result = json.loads(done.stdout)
    result["ply"] = ply
    with open(cache, "w") as f:
        json.dump(result, f, indent=1)
    return result


def clearance(run_dir, scene, origin):
    """The flight's clearance to the scene (tools/map_accuracy on truth.tum, cached in
    clearance.json): base_link's least signed distance to the scene's faces above the floor and
    its markings (negative: inside a solid; the simulator has no collisions), where, and the
    share of the poses under 0.3 m.
    None without a ground-truth trajectory."""
    truth = os.path.join(run_dir, "truth.tum")
    if not os.path.exists(truth) or os.path.getsize(truth) == 0:
        return None
    cache = os.path.join(run_dir, "clearance.json")
    if os.path.exists(cache) and os.path.getmtime(cache) >= os.path.getmtime(truth):
        with open(cache) as f:
            return json.load(f)
    cmd = [map_accuracy_tool(), "--scene", scene, "--origin", origin, "--trajectory", truth]
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=600)
    if done.returncode != 0:
        raise ValueError(done.stderr.strip() or "map_accuracy failed")
    result = json.loads(done.stdout)["clearance"]
    with open(cache, "w") as f:
        json.dump(result, f, indent=1)
    return result


def candidate_fields(detection):
    """What every accepted candidate reports: its fit, what was rejected before it, the surface
    the controller then flew, and the sim time of the detect phase (from the operator's start
    to the candidate on the panel)."""
    c = detection["candidate"]
    return {
        "inlier_share": c["inlier_share"],
        "rms_residual_m": c["rms_residual_m"],
        "status": c["status"],
        "rejected_before": len(detection.get("rejected", [])),
        "accepted_surface": detection["accepted_surface"],
        "detect_phase_s": float(detection["candidate_seen"] - detection["detect_start"]),
    }


def facade_detection_metrics(detection, planned):
    """The accepted facade against the surface planned around the true structure (the
    evaluator's surface, at the detector's stand-off from it): the offset along its normal of
    the plane the facade gives at that stand-off, and the angle between the normals. The facade
    is placed through the estimate when it was detected: its error includes the localization's."""
    c = detection["candidate"]
    point, _, _, normal = plane_frame(planned)
    c_normal = np.asarray(c["normal"], float)
    c_normal /= np.linalg.norm(c_normal)
    at_standoff = np.asarray(c["centre"], float) + c["default_standoff_m"] * c_normal
    return {
        "type": "plane",
        "anchor": detection.get("detect_phase") == "surface",
        # > 0: the facade's plane is farther from the structure than the planned one.
        "offset_error_m": float((at_standoff - point) @ normal),
        "angle_error_deg": float(math.degrees(math.acos(min(1.0, abs(float(c_normal @ normal)))))),
        "seen_width_m": c.get("width_m", 0.0),
        "seen_height_m": c.get("plane_height_m", 0.0),
        **candidate_fields(detection),
    }


def detection_metrics(detection, truth):
    """The accepted candidate against the structure's truth, as the operator would want it."""
    c = detection["candidate"]
    axis = truth["structure_truth"]["axis_m"]
    out = {
        "type": "cylinder",
        "axis_error_m": float(math.hypot(c["axis_point"][0] - axis[0], c["axis_point"][1] - axis[1])),
        "axis_error_xy_m": [c["axis_point"][0] - axis[0], c["axis_point"][1] - axis[1]],
        "radius_m": c["radius_m"],
        "true_radius_m": truth["structure_truth"]["radius_m"],
        "radius_error_m": float(c["radius_m"] - truth["structure_truth"]["radius_m"]),
        # The detected floor (the axis point's height) against the structure's true bottom: the
        # virtual cylinder's fences move with it.
        "floor_error_m": float(c["axis_point"][2] - truth["structure_truth"]["bottom_m"]),
        **candidate_fields(detection),
    }
    # Sim time from the first stereo cloud to the candidate.
    if detection.get("first_cloud_stamp") is not None:
        out["time_to_candidate_s"] = float(c["stamp"] - detection["first_cloud_stamp"])
    return out


def read_ply_triangles(path):
    """The triangles of a PLY written by tsdf_mapper (binary, float x y z, 3 vertices each)."""
    with open(path, "rb") as f:
        count = 0
        while True:
            raw = f.readline()
            if not raw:
                raise ValueError("%s has no end_header" % path)
            line = raw.decode("ascii", "replace").strip()
            if line.startswith("element vertex"):
                count = int(line.split()[2])
            if line == "end_header":
                break
        vertices = np.frombuffer(f.read(12 * count), dtype="<f4").reshape(-1, 3)
    return vertices[: len(vertices) // 3 * 3].reshape(-1, 3, 3)


def plot_mesh(run_dir, ply, title, metrics, max_triangles=60000):
    """mesh.png: the saved mesh near the structure (headless matplotlib), coloured by height: a
    perspective, and a top view of what stands between the floor and the roof (the section),
    with the pillar's true section and the accepted pillar's circle."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    tri = read_ply_triangles(ply)
    centre = tri.mean(axis=1)
    # The inspected area: within 8 m of the axis (the warehouse's far walls would dwarf it).
    keep = np.hypot(centre[:, 0], centre[:, 1]) < 8.0
    tri, centre = tri[keep], centre[keep]
    if len(tri) > max_triangles:
        # matplotlib draws some 10^4 triangles a second: the pillar whole, the rest thinned.
        near = ((np.hypot(centre[:, 0], centre[:, 1]) < 1.5) & (centre[:, 2] > 0.3)
                & (centre[:, 2] < 7.0))
        rest = np.flatnonzero(~near)
        room = max(max_triangles - int(near.sum()), 0)
        keep_rest = np.random.default_rng(0).choice(rest, min(room, len(rest)), replace=False)
        tri = np.concatenate([tri[near], tri[keep_rest]])
        centre = tri.mean(axis=1)
    colours = plt.cm.viridis(np.clip(centre[:, 2] / 8.0, 0.0, 1.0))
    fig = plt.figure(figsize=(13, 6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none", linewidths=0))
    ax.set_xlim(-8, 8)
    ax.set_ylim(-8, 8)
    ax.set_zlim(0, 8)
    ax.set_box_aspect((2, 2, 1))
    ax.view_init(elev=25, azim=-140)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("%s: TSDF mesh within 8 m of the axis\n(%d triangles, %d drawn: the pillar's all)"
                 % (title, keep.sum(), len(tri)), fontsize=10)
    ax2 = fig.add_subplot(1, 2, 2)
    standing = centre[(centre[:, 2] > 0.3) & (centre[:, 2] < 7.0)]
    ax2.scatter(standing[:, 0], standing[:, 1], c=standing[:, 2], s=0.3, cmap="viridis", vmin=0.0,
                vmax=8.0)
    det = metrics.get("detection")
    if det and det["type"] == "cylinder":
        # The true square section (the warehouse pillar is axis-aligned) and the accepted circle.
        half = det["true_radius_m"] / math.sqrt(2.0)
        ax2.plot([-half, half, half, -half, -half], [-half, -half, half, half, -half], "k", lw=0.8,
                 label="true section")
        circle = np.linspace(0.0, 2.0 * math.pi, 100)
        cx, cy = det["accepted_surface"]["point"][:2]
        ax2.plot(cx + det["radius_m"] * np.cos(circle), cy + det["radius_m"] * np.sin(circle),
                 color="tab:red", lw=0.8, label="accepted pillar (circumscribed)")
        ax2.legend(loc="upper right", fontsize=8)
    ax2.set_aspect("equal")
    ax2.set_xlim(-2.0, 2.0)
    ax2.set_ylim(-2.0, 2.0)
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("y (m)")
    ax2.set_title("top view of the mesh from 0.3 to 7 m (colour: height)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "mesh.png"), dpi=100)
    plt.close(fig)


def ground_start_markdown(metrics):
    lines = []
    det = metrics.get("detection")
    if det and det["type"] == "plane":
        s = det["accepted_surface"]
        lines += ["### Detection %s" % ("on the surface (an anchor)" if det["anchor"] else "before take-off"), "",
                  "The scripted operator accepted the cylinder_detector's facade candidate through "
                  "the detector's ~accept (the panel's Accept): \"%s\"." % det["status"], "",
                  ("The controller kept the planned surface; the facade anchors the localization "
                   "(its position fixes)." if det["anchor"] else ""), "",
                  "| detection | this run |", "|---|---|",
                  "| the facade's plane at the stand-off, along the normal (vs the plane planned around the true structure) | %+.1f cm |"
                  % (100 * det["offset_error_m"]),
                  "| angle between the normals | %.2f deg |" % det["angle_error_deg"],
                  "| facade seen | %.1f m x %.1f m |" % (det["seen_width_m"], det["seen_height_m"]),
                  "| fit | %.0f %% inliers, RMS %.1f cm |" % (100 * det["inlier_share"], 100 * det["rms_residual_m"]),
                  "| detect phase (operator start to candidate, sim) | %.2f s |" % det["detect_phase_s"],
                  "| the surface flown | plane %.1f m x %.1f m, centre (%.3f, %.3f, %.2f) |"
                  % (s["width1"], s["width2"], s["point"][0], s["point"][1], s["point"][2]), ""]
    elif det:
        s = det["accepted_surface"]
        lines += ["### Detection before take-off", "",
                  "The scripted operator accepted the cylinder_detector's candidate through the "
                  "detector's ~accept (the panel's Accept): \"%s\"." % det["status"], "",
                  "| detection | this run |", "|---|---|",
                  "| axis error (vs the true pillar) | %.1f cm (x %+.1f, y %+.1f) |"
                  % (100 * det["axis_error_m"], 100 * det["axis_error_xy_m"][0], 100 * det["axis_error_xy_m"][1]),
                  "| radius (circumscribed) | %.3f m (true %.3f m, error %+.1f cm) |"
                  % (det["radius_m"], det["true_radius_m"], 100 * det["radius_error_m"]),
                  "| floor (the surface's bottom) error | %+.1f cm |" % (100 * det["floor_error_m"]),
                  "| fit | %.0f %% inliers, RMS %.1f cm |" % (100 * det["inlier_share"], 100 * det["rms_residual_m"]),
                  "| time to candidate (from the first cloud, sim) | %s |"
                  % ("%.2f s" % det["time_to_candidate_s"] if "time_to_candidate_s" in det else "-"),
                  "| detect phase (operator start to candidate, sim) | %.2f s |" % det["detect_phase_s"],
                  "| accepted surface | cylinder r %.3f m, h %.1f m, axis (%.3f, %.3f) from z %.2f m |"
                  % (s["radius"], s["height"], s["point"][0], s["point"][1], s["point"][2]), ""]
    if det:
        a = metrics.get("distance_to_accepted_surface")
        if a:
            lines += ["The MAV flew the accepted surface, placed where the estimator saw the "
                      "structure. The indicators above are the distance to the surface planned "
                      "around the true structure (detection and localization errors included). The "
                      "true position's distance to the accepted surface: %.1f %% of time under "
                      "5 cm, %.1f %% under 10 cm, max %.1f cm; the controller's, from its estimate: "
                      "%.1f %%, %.1f %%, max %.1f cm."
                      % (100 * a["under_5cm"], 100 * a["under_10cm"], 100 * a["max_m"],
                         100 * metrics["distance_from_estimate"]["under_5cm"],
                         100 * metrics["distance_from_estimate"]["under_10cm"],
                         100 * metrics["distance_from_estimate"]["max_m"]), ""]
    m = metrics.get("map")
    if m and "rms_m" in m:
        lines += ["### Map (tsdf_mapper, saved after the segments)", "",
                  "| map | this run |", "|---|---|",
                  "| vertex RMS distance to the true scene | %.2f cm (%d vertices, %.1f %% within 5 cm) |"
                  % (100 * m["rms_m"], m["vertices"], 100 * m["within_5cm"]),
                  "| %s surface seen (<= 6 m) with a vertex within 5 cm | %.1f %% of %d samples |"
                  % (m.get("structure", "pillar"), 100 * m["coverage_5cm"], m["seen_samples"]), "",
                  "![mesh](mesh.png)", ""]
    return "\n".join(lines)


def compute_metrics(run_dir, scenario=None, scene=DEFAULT_SCENE):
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
    detection = load_detection(run_dir)
    accepted_d = accepted_outside = None
    anchored = detection is not None and detection.get("detect_phase") == "surface"
    if detection and not anchored and detection["accepted_surface"].get("type") in ("cylinder", "plane"):
        # The MAV flies the accepted surface, placed where the estimator saw the structure: the
        # paper's indicators stay the evaluator's distance to the surface planned around the
        # true structure (detection and localization errors included); the true position's
        # distance to the accepted surface is kept beside.
        accepted_d, accepted_outside = surface_distance(data["x"][sel], data["y"][sel],
                                                        data["z"][sel], detection["accepted_surface"])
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
    if "attitude_time_constant" in data:
        # The controller's model of the autopilot: identified in flight or as configured.
        identified = data["response_identified"] > 0.5
        metrics["autopilot_response"] = {
            "identified": bool(identified.any()),
            "identified_after_s": float(data["t"][identified][0] - data["t"][0])
            if identified.any() else None,
            "attitude_time_constant_s": float(data["attitude_time_constant"][-1]),
            "command_latency_s": float(data["command_latency"][-1]),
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
    if accepted_d is not None:
        metrics["distance_to_accepted_surface"] = dict(distance_shares(accepted_d, w),
                                                       max_outside_bounds_m=float(accepted_outside.max()))
    facade = detection is not None and detection["accepted_surface"].get("type") == "plane"
    truth = {}
    if detection or saved_mesh(run_dir, timeline):
        truth = structure_and_map(run_dir, timeline, scene, scenario,
                                  INSPECTED.get(scenario, "pillar"))
        if facade:
            metrics["detection"] = facade_detection_metrics(detection, surface)
        elif detection:
            metrics["detection"] = detection_metrics(detection, truth)
        if "rms_m" in truth:
            metrics["map"] = {k: truth.get(k) for k in ("structure", "vertices", "rms_m",
                                                        "within_5cm", "views", "seen_samples",
                                                        "coverage_5cm", "by_object", "ply")}
    try:
        # The map's run of map_accuracy (with the trajectory) already measured it.
        flight_clearance = truth.get("clearance") or clearance(run_dir, scene, scenario)
        if flight_clearance is not None:
            metrics["clearance"] = flight_clearance
    except (OSError, ValueError) as e:
        # A scenario that is not one of the scene's origins, or the tool not built: the rest of
        # the report stands.
        metrics["clearance_error"] = str(e)
        print("flight_report: no clearance: %s" % e, file=sys.stderr)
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
    if "distance_to_accepted_surface" in metrics:
        accepted = load_detection(run_dir)["accepted_surface"]
        axes[0].plot(t, 100 * surface_distance(data["x"][sel], data["y"][sel], data["z"][sel], accepted)[0],
                     color="tab:brown", lw=0.6, alpha=0.8, label="to the accepted surface (truth)")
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
    if metrics.get("map", {}).get("ply"):
        plot_mesh(run_dir, metrics["map"]["ply"], title, metrics)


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
    if "clearance" in metrics:
        c = metrics["clearance"]
        rows.append(("least clearance of base_link to the scene (above the floor; < 0: inside a solid)",
                     "%.2f m (%s, t = %.1f s)" % (c["min_m"], c["object"], c["t_s"]), "-"))
    if "transitions" in metrics:
        rows.append(("plane transitions (each counted once; sub-plane switches)",
                     "%d (%d)" % (metrics["transitions"]["count"], metrics["transitions"]["subplane_switches"]), "-"))
        rows.append(("max overshoot at a transition", "%.1f cm" % (100 * metrics["transitions"]["max_overshoot_m"]),
                     "%.0f cm" % (100 * paper["transition_overshoot_m"]) if "transition_overshoot_m" in paper else "-"))
    if "autopilot_response" in metrics:
        a = metrics["autopilot_response"]
        rows.append(("autopilot response in the controller's model (roll/pitch time constant, command latency)",
                     "%.2f s, %.0f ms (%s)" % (a["attitude_time_constant_s"], 1000 * a["command_latency_s"],
                                               "identified %.1f s into the flight" % a["identified_after_s"]
                                               if a["identified"] else "configured: not identified"), "-"))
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
    lines += [ground_start_markdown(metrics)]
    if "localization" in metrics:
        lines += [localization_report.markdown(metrics["localization"])]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--title", default=None)
    parser.add_argument("--scenario", default=None)
    parser.add_argument("--scene", default=DEFAULT_SCENE,
                        help="the simulated scene (its origin: the scenario), for the detection's and "
                             "the map's truth")
    args = parser.parse_args()
    metrics = compute_metrics(args.run_dir, args.scenario, args.scene)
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
