// ROS glue of the cylinder_detector node: rosparams -> its parameters and the detector's Config,
// the core's result -> SurfaceCandidate, a candidate and a stand-off -> the SetSurface request
// the operator's Accept sends, and the rviz markers. Plain functions, thread-safe
// (readCylinderDetectorParams reads the parameter server, at start-up only).
#pragma once

#include "surface_teleop/SetSurface.h"
#include "surface_teleop/SurfaceCandidate.h"
#include "surface_teleop/detection/structure_detector.h"
#include "surface_teleop/detection/structure_tracker.h"
#include "surface_teleop/ros/param_reader.h"

#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

namespace surface_teleop
{
namespace ros_glue
{
struct CylinderDetectorParams
{
  std::string mode = "cylinder";  // cylinder: the faced pillar | plane: the facade ahead
  int frames_to_accumulate = 4;   // stereo_depth's clouds per detection (5 Hz: 0.8 s)
  // The paper's virtual cylinder: 4.5 m radius around the warehouse pillar (circumscribed
  // radius 0.707 m), 7 m high from 1 m above the floor (Section IV).
  double cylinder_standoff_m = 3.79;
  double cylinder_height_m = 7.0;
  double cylinder_bottom_offset_m = 1.0;
  double plane_standoff_m = 4.0;  // the paper's plane: 4 m in front of the mezzanine
  bool detect_in_flight = false;  // the paper activates it before take-off
  // Accept sets the controller's surface at the stand-off from the structure (true), or only
  // anchors the localization on it (false: the planned surface stays; with tracking on, the
  // structure's position fixes keep the estimate where it was when the structure was accepted).
  bool accept_sets_surface = true;
  // With accept_sets_surface false and a facade: track it where the planned plane puts it
  // (plane_standoff_m, or the Accept's stand-off, behind the controller's reference), which
  // corrects the drift since take-off; false: where it was seen, which only holds it.
  bool anchor_on_plan = false;
  // With accept_sets_surface false and a facade: track it facing along the planned plane's
  // normal (the controller's surface in use, read from <controller_node>/surface at the
  // accept), not along the one seen: one view's heading is off by tenths of a degree, which a
  // fix far along the facade multiplies by its distance (detection::facadeParallelTo). The
  // seen heading is kept when the two differ by more than plan_max_angle_deg.
  bool anchor_parallel_to_plan = false;
  double plan_max_angle_deg = 5.0;
  double tf_timeout_s = 0.2;
  std::string map_frame = "map";
  std::string points_topic = "/stereo/points";
  std::string controller_status_topic = "/surface_controller/status";
  // The controller Accept sets the surface on: its authenticated action service with auth/*
  // on (doc/command_link.md, key 3), its plain set_surface with auth off.
  std::string controller_node = "/surface_controller";
  double set_surface_timeout_s = 2.0;
  detection::StructureDetector::Config detector;
  // In flight, after Accept: every cloud is aligned on the accepted structure and the position
  // it gives base_link is published as a fix for the state estimator (structure_tracker.h).
  bool track_accepted_structure = true;
  std::string base_frame = "base_link";
  std::string position_fix_topic = "/structure/position_fix";
  // An accepted facade is tracked where the tracker itself places it in the cloud it was
  // detected in (detection::facadeReferencedOnCloud), not on the detector's front layer: the
  // two differ by centimetres on a facade with relief, which every fix would carry.
  bool reference_facade_on_detection = true;
  // Anchored on the plan (anchor_on_plan), the facade is placed from its front, where the plan
  // puts it, by how far the tracker's fit lies from the front layer, and that is refined in
  // flight: on a facade with relief the fit lies where the view's mix of its parts puts it
  // (behind the front by the columns' share), and one view's mix is not the next's. Each view
  // that gives a fix also gives, drift-free, how far its fit lies from its own front layer
  // (detection::StructureAlignment::front_layer_m); the facade is tracked at the median of that
  // offset over the detection cloud and up to reference_facade_views - 1 views with a fix, each
  // seen from at least reference_facade_spacing_m from the others (detection::FacadeReference;
  // 1: the detection cloud's alone).
  int reference_facade_views = 15;
  double reference_facade_spacing_m = 1.0;
  // ... and each fix on it then puts the view's own front layer on the front, not its fit: the
  // fit follows the view's mix of the relief, the front layer is one face. The view's offset of
  // its fit from its front layer counts within +-own_front_limit_m of the reference's median
  // (detection::FacadeReference::ownFrontCorrection_m); 0: the fit's fix as it is.
  double own_front_limit_m = 0.04;
  detection::StructureTracker::Config tracker;
};

// Reads every parameter of the private NodeHandle (names = the fields' names; the detector's
// under detector/); throws ParameterError naming the first bad one.
CylinderDetectorParams readCylinderDetectorParams(const ParamReader& params);

// The candidate of one detection (type NONE with the reason when nothing was found).
SurfaceCandidate toCandidateMsg(const detection::DetectionResult& result,
                                const CylinderDetectorParams& params);

// The tracker of an accepted candidate's structure; throws std::invalid_argument for a
// candidate without one (TYPE_NONE) or with an invalid fit.
detection::StructureTracker toStructureTracker(const SurfaceCandidate& candidate,
                                               const detection::StructureTracker::Config& config);

// A facade candidate moved along its normal to where the planned plane puts it, `standoff_m`
// behind `reference_M` (the controller's reference on it): detection::facadeAnchoredOnPlan,
// which also gives `shift_m`.
SurfaceCandidate anchoredOnPlan(const SurfaceCandidate& facade, const Eigen::Vector3d& reference_M,
                                double standoff_m, double* shift_m);

// A facade candidate turned about its centre to face along `normal` (the planned plane's):
// detection::facadeParallelTo, which gives `reason` when it is left as it is. Any other
// candidate is returned as it is, with a reason.
SurfaceCandidate parallelTo(const SurfaceCandidate& facade, const Eigen::Vector3d& normal,
                            double max_angle_rad, std::string* reason);

// A facade candidate moved by `shift_m` along its normal (> 0: towards the side it faces).
SurfaceCandidate movedAlongNormal(const SurfaceCandidate& facade, double shift_m);

// A facade candidate's unit normal (map frame).
Eigen::Vector3d eigenNormal(const SurfaceCandidate& facade);

// `tracked` (a facade candidate: as seen, or anchored on the plan) moved along its normal by
// what detection::facadeReferencedOnCloud moves `seen`, the facade as detected, on its own
// cloud (map frame); `shift_m`, `reason` and `relief_offset_m` (may be null) as there. Any
// other candidate is returned as it is.
SurfaceCandidate referencedOnCloud(const SurfaceCandidate& tracked, const SurfaceCandidate& seen,
                                   const std::vector<Eigen::Vector3d>& cloud_M,
                                   const Eigen::Vector3d& sensor_M,
                                   const detection::StructureTracker::Config& config,
                                   double* shift_m, std::string* reason,
                                   double* relief_offset_m = nullptr);

// The SetSurface request of a candidate at `standoff_m` (> 0); empty message on success, else
// why the candidate cannot be set (no structure, poor fit, bad stand-off).
std::string toSetSurfaceRequest(const SurfaceCandidate& candidate, double standoff_m,
                                const CylinderDetectorParams& params, SetSurface::Request* request);

// Markers in the candidate's frame: the fitted structure (green when good, red when poor), the
// virtual surface Accept would set (translucent), the status text above.
visualization_msgs::MarkerArray toMarkers(const SurfaceCandidate& candidate,
                                          const CylinderDetectorParams& params);

}  // namespace ros_glue
}  // namespace surface_teleop
