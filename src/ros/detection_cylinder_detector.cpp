#include "surface_teleop/ros/detection_cylinder_detector.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
void readDetectorConfig(const ParamReader& params, detection::StructureDetector::Config* config)
{
  detection::StructureDetector::Config& c = *config;
  params.read("detector/voxel_size_m", &c.voxel_size_m);
  params.read("detector/max_range_m", &c.max_range_m);
  params.read("detector/floor_prior_z_m", &c.floor_prior_z_m);
  params.read("detector/floor_search_band_m", &c.floor_search_band_m);
  params.read("detector/floor_distance_m", &c.floor_distance_m);
  params.read("detector/floor_max_tilt_deg", &c.floor_max_tilt_deg);
  params.read("detector/floor_clearance_m", &c.floor_clearance_m);
  params.read("detector/floor_fallback_to_prior", &c.floor_fallback_to_prior);
  params.read("detector/cluster_tolerance_m", &c.cluster_tolerance_m);
  params.read("detector/min_cluster_points", &c.min_cluster_points);
  params.read("detector/min_pillar_height_m", &c.min_pillar_height_m);
  params.read("detector/max_pillar_width_m", &c.max_pillar_width_m);
  params.read("detector/min_pillar_radius_m", &c.min_pillar_radius_m);
  params.read("detector/max_pillar_radius_m", &c.max_pillar_radius_m);
  params.read("detector/max_bearing_deg", &c.max_bearing_deg);
  params.read("detector/normal_radius_m", &c.normal_radius_m);
  params.read("detector/axis_max_tilt_deg", &c.axis_max_tilt_deg);
  params.read("detector/normal_distance_weight", &c.normal_distance_weight);
  params.read("detector/ransac_iterations", &c.ransac_iterations);
  params.read("detector/slice_height_m", &c.slice_height_m);
  params.read("detector/square_cost_ratio", &c.square_cost_ratio);
  params.read("detector/silhouette_fattening_rad", &c.silhouette_fattening_rad);
  params.read("detector/silhouette_edge_band_rad", &c.silhouette_edge_band_rad);
  params.read("detector/inlier_distance_m", &c.inlier_distance_m);
  params.read("detector/depth_noise_at_1m_m", &c.depth_noise_at_1m_m);
  params.read("detector/min_inlier_share", &c.min_inlier_share);
  params.read("detector/max_rms_residual_m", &c.max_rms_residual_m);
  params.read("detector/facade_distance_m", &c.facade_distance_m);
  params.read("detector/min_facade_width_m", &c.min_facade_width_m);
  params.read("detector/min_facade_height_m", &c.min_facade_height_m);
  params.read("detector/max_facade_angle_deg", &c.max_facade_angle_deg);
  params.read("detector/facade_max_points", &c.facade_max_points);
  params.read("detector/facade_relief_m", &c.facade_relief_m);
  params.read("detector/facade_layer_search_m", &c.facade_layer_search_m);
  params.read("detector/facade_front_layer_share", &c.facade_front_layer_share);
  const std::string error = detection::validate(c);
  if (!error.empty())
  {
    // validate() names the field first: make it the parameter's full name.
    const std::size_t space = error.find(' ');
    throw ParameterError("parameter " + params.resolved("detector/" + error.substr(0, space)) +
                         error.substr(space));
  }
}

void readTrackerConfig(const ParamReader& params, detection::StructureTracker::Config* config)
{
  detection::StructureTracker::Config& c = *config;
  params.read("tracker/gate_m", &c.gate_m);
  params.read("tracker/max_range_m", &c.max_range_m);
  params.read("tracker/floor_clearance_m", &c.floor_clearance_m);
  params.read("tracker/facade_margin_m", &c.facade_margin_m);
  int max_points = static_cast<int>(c.max_points), min_points = static_cast<int>(c.min_points);
  params.read("tracker/max_points", &max_points);
  params.read("tracker/min_points", &min_points);
  if (max_points < 3 || min_points < 3)
    throw ParameterError("parameters " + params.resolved("tracker/max_points") + " and " +
                         params.resolved("tracker/min_points") + " must be >= 3");
  c.max_points = static_cast<std::size_t>(max_points);
  c.min_points = static_cast<std::size_t>(min_points);
  params.read("tracker/huber_m", &c.huber_m);
  params.read("tracker/iterations", &c.iterations);
  params.read("tracker/point_sigma_m", &c.point_sigma_m);
  params.read("tracker/independent_points", &c.independent_points);
  params.read("tracker/min_std_m", &c.min_std_m);
  params.read("tracker/facade_min_std_m", &c.facade_min_std_m);
  params.read("tracker/min_information_share", &c.min_information_share);
  params.read("tracker/unobserved_std_m", &c.unobserved_std_m);
  params.read("tracker/max_correction_m", &c.max_correction_m);
  params.read("tracker/max_rms_m", &c.max_rms_m);
  params.read("tracker/max_rms_detection_ratio", &c.max_rms_detection_ratio);
  params.read("tracker/facade_gate_follows_fit", &c.facade_gate_follows_fit);
  params.read("tracker/facade_max_incidence_deg", &c.facade_max_incidence_deg);
  params.read("tracker/facade_heading_std_deg", &c.facade_heading_std_deg);
  params.read("tracker/facade_layer_band_m", &c.facade_layer_band_m);
  params.read("tracker/facade_front_layer_share", &c.facade_front_layer_share);
  const std::string error = detection::validate(c);
  if (!error.empty())
  {
    const std::size_t space = error.find(' ');
    throw ParameterError("parameter " + params.resolved("tracker/" + error.substr(0, space)) +
                         error.substr(space));
  }
}

void requirePositive(const ParamReader& params, const std::string& name, double value)
{
  if (!(std::isfinite(value) && value > 0.0))
    throw ParameterError("parameter " + params.resolved(name) + " must be > 0");
}

void requireNonEmpty(const ParamReader& params, const std::string& name, const std::string& value)
{
  if (value.empty())
    throw ParameterError("parameter " + params.resolved(name) + " must not be empty");
}

geometry_msgs::Point point(const Eigen::Vector3d& p)
{
  geometry_msgs::Point msg;
  msg.x = p.x();
  msg.y = p.y();
  msg.z = p.z();
  return msg;
}

geometry_msgs::Vector3 vector(const Eigen::Vector3d& v)
{
  geometry_msgs::Vector3 msg;
  msg.x = v.x();
  msg.y = v.y();
  msg.z = v.z();
  return msg;
}

Eigen::Vector3d eigen(const geometry_msgs::Point& p)
{
  return Eigen::Vector3d(p.x, p.y, p.z);
}

Eigen::Vector3d eigen(const geometry_msgs::Vector3& v)
{
  return Eigen::Vector3d(v.x, v.y, v.z);
}

void setQuality(const detection::FitQuality& q, SurfaceCandidate* msg)
{
  msg->good_fit = q.good;
  msg->points = static_cast<std::uint32_t>(q.points);
  msg->inlier_share = q.inlier_share;
  msg->rms_residual = q.rms_residual_m;
}
}  // namespace

CylinderDetectorParams readCylinderDetectorParams(const ParamReader& params)
{
  CylinderDetectorParams p;
  params.read("mode", &p.mode);
  params.read("frames_to_accumulate", &p.frames_to_accumulate);
  params.read("cylinder_standoff_m", &p.cylinder_standoff_m);
  params.read("cylinder_height_m", &p.cylinder_height_m);
  params.read("cylinder_bottom_offset_m", &p.cylinder_bottom_offset_m);
  params.read("plane_standoff_m", &p.plane_standoff_m);
  params.read("detect_in_flight", &p.detect_in_flight);
  params.read("accept_sets_surface", &p.accept_sets_surface);
  params.read("anchor_on_plan", &p.anchor_on_plan);
  params.read("anchor_parallel_to_plan", &p.anchor_parallel_to_plan);
  params.read("plan_max_angle_deg", &p.plan_max_angle_deg);
  params.read("tf_timeout_s", &p.tf_timeout_s);
  params.read("map_frame", &p.map_frame);
  params.read("points_topic", &p.points_topic);
  params.read("controller_status_topic", &p.controller_status_topic);
  params.read("controller_node", &p.controller_node);
  params.read("set_surface_timeout_s", &p.set_surface_timeout_s);
  params.read("track_accepted_structure", &p.track_accepted_structure);
  params.read("base_frame", &p.base_frame);
  params.read("position_fix_topic", &p.position_fix_topic);
  params.read("reference_facade_on_detection", &p.reference_facade_on_detection);
  params.read("reference_facade_views", &p.reference_facade_views);
  params.read("reference_facade_spacing_m", &p.reference_facade_spacing_m);
  params.read("own_front_limit_m", &p.own_front_limit_m);
  if (p.mode != "cylinder" && p.mode != "plane")
    throw ParameterError("parameter " + params.resolved("mode") + " ('" + p.mode +
                         "') must be 'cylinder' or 'plane'");
  if (p.frames_to_accumulate < 1 || p.frames_to_accumulate > 100)
    throw ParameterError("parameter " + params.resolved("frames_to_accumulate") +
                         " must be in [1, 100]");
  requirePositive(params, "cylinder_standoff_m", p.cylinder_standoff_m);
  requirePositive(params, "cylinder_height_m", p.cylinder_height_m);
  if (!(std::isfinite(p.cylinder_bottom_offset_m) && p.cylinder_bottom_offset_m >= 0.0))
    throw ParameterError("parameter " + params.resolved("cylinder_bottom_offset_m") +
                         " must be >= 0");
  requirePositive(params, "plane_standoff_m", p.plane_standoff_m);
  if (!(std::isfinite(p.plan_max_angle_deg) && p.plan_max_angle_deg >= 0.0 &&
        p.plan_max_angle_deg <= 90.0))
    throw ParameterError("parameter " + params.resolved("plan_max_angle_deg") +
                         " must be in [0, 90]");
  if (p.reference_facade_views < 1 || p.reference_facade_views > 1000)
    throw ParameterError("parameter " + params.resolved("reference_facade_views") +
                         " must be in [1, 1000]");
  if (!(std::isfinite(p.reference_facade_spacing_m) && p.reference_facade_spacing_m >= 0.0))
    throw ParameterError("parameter " + params.resolved("reference_facade_spacing_m") +
                         " must be >= 0");
  requirePositive(params, "tf_timeout_s", p.tf_timeout_s);
  requirePositive(params, "set_surface_timeout_s", p.set_surface_timeout_s);
  requireNonEmpty(params, "map_frame", p.map_frame);
  requireNonEmpty(params, "points_topic", p.points_topic);
  requireNonEmpty(params, "controller_node", p.controller_node);
  requireNonEmpty(params, "base_frame", p.base_frame);
  requireNonEmpty(params, "position_fix_topic", p.position_fix_topic);
  if (!p.accept_sets_surface && !p.track_accepted_structure)
    throw ParameterError("parameter " + params.resolved("accept_sets_surface") + " is false and " +
                         params.resolved("track_accepted_structure") +
                         " too: Accept would do nothing");
  readDetectorConfig(params, &p.detector);
  readTrackerConfig(params, &p.tracker);
  if (!(std::isfinite(p.own_front_limit_m) && p.own_front_limit_m >= 0.0 &&
        p.own_front_limit_m < p.tracker.gate_m))
    throw ParameterError("parameter " + params.resolved("own_front_limit_m") +
                         " must be in [0, tracker/gate_m)");
  return p;
}

SurfaceCandidate toCandidateMsg(const detection::DetectionResult& result,
                                const CylinderDetectorParams& params)
{
  SurfaceCandidate msg;
  msg.header.frame_id = params.map_frame;
  msg.status = result.summary;
  if (result.pillar)
  {
    const detection::PillarFit& fit = *result.pillar;
    msg.type = SurfaceCandidate::TYPE_CYLINDER;
    msg.shape = fit.shape == detection::PillarShape::kSquare ? SurfaceCandidate::SHAPE_SQUARE
                                                             : SurfaceCandidate::SHAPE_ROUND;
    msg.axis_point = point(fit.axis_point_m);
    msg.radius = fit.radius_m;
    msg.side = fit.side_m;
    msg.yaw = fit.yaw_rad;
    msg.height = fit.height_m;
    setQuality(fit.quality, &msg);
    msg.default_standoff = params.cylinder_standoff_m;
  }
  else if (result.facade)
  {
    const detection::FacadeFit& fit = *result.facade;
    msg.type = SurfaceCandidate::TYPE_PLANE;
    msg.centre = point(fit.centre_m);
    msg.normal = vector(fit.normal);
    msg.u1 = vector(fit.u1);
    msg.width = fit.width_m;
    msg.plane_height = fit.height_m;
    setQuality(fit.quality, &msg);
    msg.default_standoff = params.plane_standoff_m;
  }
  else
  {
    msg.type = SurfaceCandidate::TYPE_NONE;
    return msg;
  }
  // A poor fit's surface is shown too (the operator sees what it would be); Accept refuses it.
  SetSurface::Request surface;
  toSetSurfaceRequest(msg, msg.default_standoff, params, &surface);
  msg.surface_point = surface.point;
  msg.surface_radius = surface.radius;
  msg.surface_height = surface.height;
  msg.surface_u1 = surface.u1;
  msg.surface_u2 = surface.u2;
  msg.surface_width1 = surface.width1;
  msg.surface_width2 = surface.width2;
  return msg;
}

namespace
{
// A facade candidate's fit.
detection::FacadeFit facadeOf(const SurfaceCandidate& c)
{
  detection::FacadeFit fit;
  fit.centre_m = eigen(c.centre);
  fit.normal = eigen(c.normal);
  fit.u1 = eigen(c.u1);
  fit.width_m = c.width;
  fit.height_m = c.plane_height;
  fit.quality.rms_residual_m = c.rms_residual;
  return fit;
}
}  // namespace

detection::StructureTracker toStructureTracker(const SurfaceCandidate& c,
                                               const detection::StructureTracker::Config& config)
{
  if (c.type == SurfaceCandidate::TYPE_CYLINDER)
  {
    detection::PillarFit fit;
    fit.shape = c.shape == SurfaceCandidate::SHAPE_SQUARE ? detection::PillarShape::kSquare
                                                          : detection::PillarShape::kRound;
    fit.axis_point_m = eigen(c.axis_point);
    fit.radius_m = c.radius;
    fit.side_m = c.side;
    fit.yaw_rad = c.yaw;
    fit.height_m = c.height;
    return detection::StructureTracker(fit, config);
  }
  if (c.type == SurfaceCandidate::TYPE_PLANE)
    return detection::StructureTracker(facadeOf(c), config);
  throw std::invalid_argument("no structure to track: " + c.status);
}

SurfaceCandidate anchoredOnPlan(const SurfaceCandidate& facade, const Eigen::Vector3d& reference_M,
                                double standoff_m, double* shift_m)
{
  const detection::FacadeFit planned =
      detection::facadeAnchoredOnPlan(facadeOf(facade), reference_M, standoff_m, shift_m);
  SurfaceCandidate moved = facade;
  moved.centre = point(planned.centre_m);
  return moved;
}

SurfaceCandidate parallelTo(const SurfaceCandidate& facade, const Eigen::Vector3d& normal,
                            double max_angle_rad, std::string* reason)
{
  if (facade.type != SurfaceCandidate::TYPE_PLANE)
  {
    if (reason)
      *reason = "not a facade";
    return facade;
  }
  const detection::FacadeFit turned =
      detection::facadeParallelTo(facadeOf(facade), normal, max_angle_rad, reason);
  SurfaceCandidate out = facade;
  out.normal = vector(turned.normal);
  out.u1 = vector(turned.u1);
  return out;
}

SurfaceCandidate referencedOnCloud(const SurfaceCandidate& tracked, const SurfaceCandidate& seen,
                                   const std::vector<Eigen::Vector3d>& cloud_M,
                                   const Eigen::Vector3d& sensor_M,
                                   const detection::StructureTracker::Config& config,
                                   double* shift_m, std::string* reason, double* relief_offset_m)
{
  double shift = 0.0, relief = std::numeric_limits<double>::quiet_NaN();
  if (tracked.type == SurfaceCandidate::TYPE_PLANE && seen.type == SurfaceCandidate::TYPE_PLANE)
  {
    detection::facadeReferencedOnCloud(facadeOf(seen), cloud_M, sensor_M, config, &shift, reason,
                                       &relief);
  }
  else if (reason)
  {
    *reason = "not a facade";
  }
  if (relief_offset_m)
    *relief_offset_m = relief;
  if (shift_m)
    *shift_m = shift;
  return movedAlongNormal(tracked, shift);
}

Eigen::Vector3d eigenNormal(const SurfaceCandidate& facade)
{
  return eigen(facade.normal).normalized();
}

SurfaceCandidate movedAlongNormal(const SurfaceCandidate& facade, double shift_m)
{
  SurfaceCandidate moved = facade;
  moved.centre = point(eigen(facade.centre) + shift_m * eigen(facade.normal).normalized());
  return moved;
}

std::string toSetSurfaceRequest(const SurfaceCandidate& c, double standoff_m,
                                const CylinderDetectorParams& params, SetSurface::Request* request)
{
  *request = SetSurface::Request();
  if (!(std::isfinite(standoff_m) && standoff_m > 0.0 && standoff_m < 50.0))
    return "the stand-off must be in (0, 50) m";
  if (c.type == SurfaceCandidate::TYPE_CYLINDER)
  {
    // The paper's cylinder: `point` is the axis point at its bottom.
    request->type = SetSurface::Request::CYLINDER;
    request->point = c.axis_point;
    request->point.z += params.cylinder_bottom_offset_m;
    request->radius = c.radius + standoff_m;
    request->height = params.cylinder_height_m;
  }
  else if (c.type == SurfaceCandidate::TYPE_PLANE)
  {
    // u1 x u2 = the normal, from the facade towards the MAV (config/surfaces/plane.yaml).
    request->type = SetSurface::Request::PLANE;
    request->point = point(eigen(c.centre) + standoff_m * eigen(c.normal));
    request->u1 = c.u1;
    request->u2 = vector(Eigen::Vector3d::UnitZ());
    request->width1 = c.width;
    request->width2 = c.plane_height;
  }
  else
  {
    return "no candidate: " + c.status;
  }
  if (!c.good_fit)
  {
    std::ostringstream out;
    out.precision(3);
    out << "poor fit (" << 100.0 * c.inlier_share << " % inliers, RMS " << 100.0 * c.rms_residual
        << " cm): not accepted";
    return out.str();
  }
  return "";
}

visualization_msgs::MarkerArray toMarkers(const SurfaceCandidate& c,
                                          const CylinderDetectorParams& params)
{
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  markers.markers.push_back(clear);

  visualization_msgs::Marker base;
  base.header = c.header;
  base.pose.orientation.w = 1.0;
  base.action = visualization_msgs::Marker::ADD;
  base.color.a = 0.8f;
  base.color.r = c.good_fit ? 0.1f : 0.9f;
  base.color.g = c.good_fit ? 0.8f : 0.1f;
  base.color.b = 0.1f;

  visualization_msgs::Marker text = base;
  text.ns = "candidate_status";
  text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  text.scale.z = 0.3;
  text.color.r = text.color.g = text.color.b = 1.0f;
  text.text = c.status;

  if (c.type == SurfaceCandidate::TYPE_CYLINDER)
  {
    visualization_msgs::Marker pillar = base;
    pillar.ns = "candidate_structure";
    pillar.type = c.shape == SurfaceCandidate::SHAPE_SQUARE ? visualization_msgs::Marker::CUBE
                                                            : visualization_msgs::Marker::CYLINDER;
    pillar.pose.position = c.axis_point;
    pillar.pose.position.z += c.height / 2.0;
    pillar.pose.orientation.z = std::sin(c.yaw / 2.0);
    pillar.pose.orientation.w = std::cos(c.yaw / 2.0);
    pillar.scale.x = pillar.scale.y = c.side;
    pillar.scale.z = c.height;
    markers.markers.push_back(pillar);

    visualization_msgs::Marker surface = base;
    surface.ns = "candidate_surface";
    surface.type = visualization_msgs::Marker::CYLINDER;
    surface.pose.position = c.surface_point;
    surface.pose.position.z += c.surface_height / 2.0;
    surface.scale.x = surface.scale.y = 2.0 * c.surface_radius;
    surface.scale.z = c.surface_height;
    surface.color.a = 0.15f;
    markers.markers.push_back(surface);
    text.pose.position = c.axis_point;
    text.pose.position.z += c.height + 0.5;
  }
  else if (c.type == SurfaceCandidate::TYPE_PLANE)
  {
    // A thin box along u1 (x), the normal (y) and up (z).
    Eigen::Matrix3d R;
    R.col(0) = eigen(c.u1);
    R.col(1) = eigen(c.normal);
    R.col(2) = Eigen::Vector3d::UnitZ();
    const Eigen::Quaterniond q(R);
    visualization_msgs::Marker facade = base;
    facade.ns = "candidate_structure";
    facade.type = visualization_msgs::Marker::CUBE;
    facade.pose.position = c.centre;
    facade.pose.orientation.x = q.x();
    facade.pose.orientation.y = q.y();
    facade.pose.orientation.z = q.z();
    facade.pose.orientation.w = q.w();
    facade.scale.x = c.width;
    facade.scale.y = 0.05;
    facade.scale.z = c.plane_height;
    markers.markers.push_back(facade);
    visualization_msgs::Marker surface = facade;
    surface.ns = "candidate_surface";
    surface.pose.position = c.surface_point;
    surface.color.a = 0.15f;
    markers.markers.push_back(surface);
    text.pose.position = c.centre;
    text.pose.position.z += c.plane_height / 2.0 + 0.5;
  }
  else
  {
    text.header.frame_id = params.map_frame;
  }
  markers.markers.push_back(text);
  return markers;
}

}  // namespace ros_glue
}  // namespace surface_teleop
