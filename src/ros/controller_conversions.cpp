#include "surface_teleop/ros/controller_conversions.h"

#include "surface_teleop/control/cylinder_surface.h"
#include "surface_teleop/control/plane_surface.h"
#include "surface_teleop/control/tunnel_surface.h"

#include <tf2_eigen/tf2_eigen.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
Eigen::Vector3d toEigen(const geometry_msgs::Point& p)
{
  return Eigen::Vector3d(p.x, p.y, p.z);
}
Eigen::Vector3d toEigen(const geometry_msgs::Vector3& v)
{
  return Eigen::Vector3d(v.x, v.y, v.z);
}
geometry_msgs::Point toPoint(const Eigen::Vector3d& v)
{
  return tf2::toMsg(v);
}
geometry_msgs::Vector3 toVector(const Eigen::Vector3d& v)
{
  geometry_msgs::Vector3 out;
  return tf2::toMsg(v, out);
}

std_msgs::ColorRGBA color(float r, float g, float b, float a)
{
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

visualization_msgs::Marker marker(const std::string& ns, int id, int type, const ros::Time& stamp,
                                  const std::string& frame_id)
{
  visualization_msgs::Marker m;
  m.header.stamp = stamp;
  m.header.frame_id = frame_id;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  return m;
}

void addQuad(visualization_msgs::Marker* m, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
             const Eigen::Vector3d& c, const Eigen::Vector3d& d)
{
  for (const Eigen::Vector3d* p : {&a, &b, &c, &a, &c, &d})
    m->points.push_back(toPoint(*p));
}

void addPlaneQuad(visualization_msgs::Marker* m, const control::PlaneSurface& plane)
{
  const std::vector<control::EdgeSegment> edges = plane.outline();  // u1 min, u1 max, ...
  addQuad(m, edges[0].from, edges[1].from, edges[1].to, edges[0].to);
}

}  // namespace

control::ControllerConfig readControllerConfig(const ParamReader& p)
{
  control::ControllerConfig c;
  p.read("input/max_speed_mps", &c.input.max_speed_mps);
  p.read("input/min_speed_mps", &c.input.min_speed_mps);
  p.read("input/max_yaw_rate_radps", &c.input.max_yaw_rate_radps);
  p.read("input/min_yaw_rate_radps", &c.input.min_yaw_rate_radps);
  p.read("input/max_acceleration_mps2", &c.input.max_acceleration_mps2);
  p.read("filter/activation_distance_m", &c.filter.activation_distance_m);
  p.read("filter/repulsion_gain", &c.filter.repulsion_gain);
  p.read("filter/braking_time_s", &c.filter.braking_time_s);
  p.read("filter/keep_inward_operator_velocity", &c.filter.keep_inward_operator_velocity);
  p.read("filter/brake_on_measured_speed", &c.filter.brake_on_measured_speed);
  c.filter.max_speed_mps = c.input.max_speed_mps;  // one v_max for eqs. (9) and (14)
  p.read("feedback/kp_horizontal", &c.feedback.kp_horizontal);
  p.read("feedback/kd_horizontal", &c.feedback.kd_horizontal);
  p.read("feedback/kp_vertical", &c.feedback.kp_vertical);
  p.read("feedback/kd_vertical", &c.feedback.kd_vertical);
  // The parameter is in degrees, the core in radians: checked here so the error names it.
  double max_tilt_deg = c.feedback.max_tilt_rad * 180.0 / M_PI;
  p.read("feedback/max_tilt_deg", &max_tilt_deg);
  if (!(max_tilt_deg > 0.0 && max_tilt_deg <= 35.0))
    throw ParameterError("invalid parameter " + p.resolved("feedback/max_tilt_deg") +
                         " must be in (0, 35] deg, the M100's limit (got " +
                         std::to_string(max_tilt_deg) + ")");
  c.feedback.max_tilt_rad = max_tilt_deg * M_PI / 180.0;
  p.read("feedback/hover_thrust_percent", &c.feedback.hover_thrust_percent);
  p.read("feedback/min_thrust_percent", &c.feedback.min_thrust_percent);
  p.read("feedback/max_thrust_percent", &c.feedback.max_thrust_percent);
  p.read("feedback/gravity_mps2", &c.feedback.gravity_mps2);
  p.read("feedback/curvature_feedforward", &c.feedback.curvature_feedforward);
  p.read("yaw/kp_yaw", &c.yaw.kp_yaw);
  p.read("yaw/max_yaw_rate_radps", &c.yaw.max_yaw_rate_radps);
  p.read("yaw/feedforward_operator_rate", &c.yaw.feedforward_operator_rate);
  p.read("yaw/feedforward_automatic_rate", &c.yaw.feedforward_automatic_rate);
  p.read("guard/timeout_s", &c.guard.timeout_s);
  p.read("guard/reject_speed_mps", &c.guard.reject_speed_mps);
  p.read("guard/reject_yaw_rate_radps", &c.guard.reject_yaw_rate_radps);
  p.read("guard/max_delay_s", &c.guard.max_delay_s);
  p.read("guard/max_future_s", &c.guard.max_future_s);
  p.read("guard/clock_step_commands", &c.guard.clock_step_commands);
  p.read("guard/clock_step_spread_s", &c.guard.clock_step_spread_s);
  p.read("guard/clock_step_min_span_s", &c.guard.clock_step_min_span_s);
  p.read("mission/approach_speed_mps", &c.mission.approach_speed_mps);
  p.read("mission/approach_deceleration_mps2", &c.mission.approach_deceleration_mps2);
  p.read("mission/approach_lookahead_s", &c.mission.approach_lookahead_s);
  p.read("mission/capture_distance_m", &c.mission.capture_distance_m);
  p.read("mission/zero_input_hold_delay_s", &c.mission.zero_input_hold_delay_s);
  p.read("mission/hold_capture_speed_mps", &c.mission.hold_capture_speed_mps);
  p.read("mission/takeoff_timeout_s", &c.mission.takeoff_timeout_s);
  p.read("mission/landing_clearance_m", &c.mission.landing_clearance_m);
  p.read("mission/landing_max_back_away_m", &c.mission.landing_max_back_away_m);
  p.read("failsafe/link_lost_land_s", &c.failsafe.link_lost_land_s);
  p.read("failsafe/odometry_lost_land_s", &c.failsafe.odometry_lost_land_s);
  p.read("failsafe/battery_warn_percent", &c.failsafe.battery_warn_percent);
  p.read("failsafe/battery_land_percent", &c.failsafe.battery_land_percent);
  p.read("odometry_timeout_s", &c.odometry_timeout_s);
  p.read("disturbance/enabled", &c.disturbance.enabled);
  p.read("disturbance/bandwidth_radps", &c.disturbance.bandwidth_radps);
  p.read("disturbance/max_estimate_mps2", &c.disturbance.max_estimate_mps2);
  p.read("disturbance/actuator_time_constant_s", &c.disturbance.actuator_time_constant_s);
  p.read("disturbance/attitude_bandwidth_radps", &c.disturbance.attitude_bandwidth_radps);
  p.read("prediction/enabled", &c.prediction.enabled);
  p.read("prediction/localization_latency_s", &c.prediction.localization_latency_s);
  p.read("prediction/measure_localization_latency", &c.prediction.measure_localization_latency);
  p.read("prediction/command_latency_s", &c.prediction.command_latency_s);
  p.read("prediction/lookahead_s", &c.prediction.lookahead_s);
  p.read("prediction/attitude_time_constant_s", &c.prediction.attitude_time_constant_s);
  p.read("prediction/attitude_damping_ratio", &c.prediction.attitude_damping_ratio);
  p.read("prediction/vertical_time_constant_s", &c.prediction.vertical_time_constant_s);
  p.read("prediction/identification/enabled", &c.prediction.identification.enabled);
  p.read("prediction/identification/window_s", &c.prediction.identification.window_s);
  p.read("prediction/identification/min_excitation_mps2",
         &c.prediction.identification.min_excitation_mps2);
  p.read("prediction/identification/min_time_s", &c.prediction.identification.min_time_s);
  p.read("prediction/identification/min_fit", &c.prediction.identification.min_fit);
  p.read("prediction/identification/min_time_constant_s",
         &c.prediction.identification.min_time_constant_s);
  p.read("prediction/identification/max_time_constant_s",
         &c.prediction.identification.max_time_constant_s);
  p.read("prediction/identification/time_constant_step_s",
         &c.prediction.identification.time_constant_step_s);
  p.read("prediction/identification/min_delay_s", &c.prediction.identification.min_delay_s);
  p.read("prediction/identification/max_delay_s", &c.prediction.identification.max_delay_s);
  p.read("prediction/identification/delay_step_s", &c.prediction.identification.delay_step_s);
  p.read("anticipation/tunnel_junction_radius_m", &c.anticipation.tunnel_junction_radius_m);
  p.read("anticipation/lookahead_s", &c.anticipation.anticipation_s);
  p.read("anticipation/tunnel_switch_hysteresis_m", &c.anticipation.tunnel_switch_hysteresis_m);
  const std::string reason = control::validate(c);
  if (!reason.empty())
  {
    // "feedback.kp_vertical must be ..." -> the parameter "~feedback/kp_vertical".
    std::string name = reason.substr(0, reason.find_first_of(" :"));
    std::replace(name.begin(), name.end(), '.', '/');
    throw ParameterError("invalid parameter " + p.resolved(name) + " (" + reason + ")");
  }
  return c;
}

control::SurfaceSpec readSurfaceSpec(const ParamReader& p, const std::string& ns)
{
  control::SurfaceSpec s;
  std::string type;
  p.require(ns + "/type", &type);
  if (type == "cylinder")
    s.type = control::SurfaceType::kCylinder;
  else if (type == "plane")
    s.type = control::SurfaceType::kPlane;
  else if (type == "tunnel")
    s.type = control::SurfaceType::kTunnel;
  else
    throw ParameterError("parameter " + p.resolved(ns + "/type") + " must be cylinder, plane or " +
                         "tunnel (got '" + type + "')");
  p.require(ns + "/point", &s.point);
  switch (s.type)
  {
    case control::SurfaceType::kCylinder:
      p.require(ns + "/radius", &s.radius_m);
      p.require(ns + "/height", &s.height_m);
      break;
    case control::SurfaceType::kPlane:
      p.require(ns + "/u1", &s.u1);
      p.require(ns + "/u2", &s.u2);
      p.require(ns + "/width1", &s.width1_m);
      p.require(ns + "/width2", &s.width2_m);
      break;
    case control::SurfaceType::kTunnel:
      p.require(ns + "/u_axis", &s.u_axis);
      p.require(ns + "/length", &s.length_m);
      p.require(ns + "/width_bottom", &s.width_bottom_m);
      p.require(ns + "/width_top", &s.width_top_m);
      p.require(ns + "/height", &s.height_m);
      break;
  }
  return s;
}

void writeSurfaceSpec(const ros::NodeHandle& nh, const std::string& ns,
                      const control::SurfaceSpec& s)
{
  const auto vec = [](const Eigen::Vector3d& v) {
    return std::vector<double>{v.x(), v.y(), v.z()};
  };
  nh.deleteParam(ns);
  nh.setParam(ns + "/type", control::toString(s.type));
  nh.setParam(ns + "/point", vec(s.point));
  switch (s.type)
  {
    case control::SurfaceType::kCylinder:
      nh.setParam(ns + "/radius", s.radius_m);
      nh.setParam(ns + "/height", s.height_m);
      break;
    case control::SurfaceType::kPlane:
      nh.setParam(ns + "/u1", vec(s.u1));
      nh.setParam(ns + "/u2", vec(s.u2));
      nh.setParam(ns + "/width1", s.width1_m);
      nh.setParam(ns + "/width2", s.width2_m);
      break;
    case control::SurfaceType::kTunnel:
      nh.setParam(ns + "/u_axis", vec(s.u_axis));
      nh.setParam(ns + "/length", s.length_m);
      nh.setParam(ns + "/width_bottom", s.width_bottom_m);
      nh.setParam(ns + "/width_top", s.width_top_m);
      nh.setParam(ns + "/height", s.height_m);
      break;
  }
}

control::SurfaceSpec fromMessage(const SetSurface::Request& r)
{
  control::SurfaceSpec s;
  s.type = static_cast<control::SurfaceType>(r.type);
  s.point = toEigen(r.point);
  s.radius_m = r.radius;
  s.height_m = r.height;
  s.u1 = toEigen(r.u1);
  s.u2 = toEigen(r.u2);
  s.width1_m = r.width1;
  s.width2_m = r.width2;
  s.u_axis = toEigen(r.u_axis);
  s.length_m = r.length;
  s.width_bottom_m = r.width_bottom;
  s.width_top_m = r.width_top;
  return s;
}

control::OperatorCommand fromMessage(const TeleopCommand& m)
{
  control::OperatorCommand c;
  c.sequence = m.sequence;
  c.v2_mps = m.v_tangential_2;
  c.v3_mps = m.v_tangential_3;
  c.yaw_rate_radps = m.yaw_rate;
  c.orientation_mode = m.orientation_mode;
  c.stick_mapping = m.stick_mapping;
  c.enable = m.enable;
  c.stamp_s = m.header.stamp.toSec();
  c.sender = m.key_id;
  return c;
}

control::VehicleState fromMessage(const nav_msgs::Odometry& odometry)
{
  control::VehicleState s;
  const auto& p = odometry.pose.pose.position;
  const auto& q = odometry.pose.pose.orientation;
  const Eigen::Quaterniond q_map_base(q.w, q.x, q.y, q.z);
  s.position = Eigen::Vector3d(p.x, p.y, p.z);
  s.velocity = q_map_base.normalized() * toEigen(odometry.twist.twist.linear);
  const Eigen::Matrix3d r = q_map_base.normalized().toRotationMatrix();
  s.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  s.thrust_axis = r.col(2);
  s.stamp_s = odometry.header.stamp.toSec();
  return s;
}

sensor_msgs::Joy toSetpoint(const control::ControlOutput& o, const ros::Time& stamp)
{
  sensor_msgs::Joy joy;
  joy.header.stamp = stamp;
  joy.header.frame_id = "base_link";
  joy.axes = {static_cast<float>(o.attitude.roll_rad), static_cast<float>(o.attitude.pitch_rad),
              static_cast<float>(o.attitude.thrust_percent),
              static_cast<float>(o.yaw_rate_cmd_radps),
              static_cast<float>(kDjiFlagAngleThrustYawRate)};
  return joy;
}

ControllerStatus toStatus(const control::ControlOutput& o, const control::SurfaceController& c,
                          bool odometry_ok, const ros::Time& stamp, const std::string& frame_id)
{
  ControllerStatus s;
  s.header.stamp = stamp;
  s.header.frame_id = frame_id;
  s.state = static_cast<std::uint8_t>(o.state);
  s.state_name = control::toString(o.state);
  s.on_surface = o.on_surface;
  s.surface_type = c.surface() ? static_cast<std::uint8_t>(c.surface()->type())
                               : static_cast<std::uint8_t>(ControllerStatus::SURFACE_NONE);
  s.active_subplane = static_cast<std::int8_t>(o.subplane);
  s.xi_des = toPoint(o.xi_des);
  s.v_des = toVector(o.v_des);
  s.v_filtered_2 = o.v_filtered.x();
  s.v_filtered_3 = o.v_filtered.y();
  s.v_operator_2 = o.v_operator.x();
  s.v_operator_3 = o.v_operator.y();
  s.active_edges = o.active_edges;
  s.distance_to_surface = o.distance_to_surface_m;
  s.disturbance = toVector(o.disturbance);
  s.yaw_des = o.yaw_des_rad;
  s.roll_cmd = o.attitude.roll_rad;
  s.pitch_cmd = o.attitude.pitch_rad;
  s.thrust_cmd_percent = o.attitude.thrust_percent;
  s.yaw_rate_cmd = o.yaw_rate_cmd_radps;
  s.setpoint_sent = o.send_setpoint;
  s.commands_rejected = c.rejectedCommands();
  s.teleop_link_ok = o.link_ok;
  s.odometry_ok = odometry_ok;
  s.localization_health = static_cast<std::uint8_t>(c.localizationHealth());
  s.localization_reason = c.localizationReason();
  s.landing_phase = static_cast<std::uint8_t>(o.landing_phase);
  const control::FailsafeStatus& f = c.failsafe();
  s.failsafe = static_cast<std::uint8_t>(f.action);
  s.failsafe_name = control::toString(f.action);
  s.failsafe_reason = f.reason;
  s.failsafe_link_lost = f.link_lost;
  s.failsafe_odometry_lost = f.odometry_lost;
  s.failsafe_battery_low = f.battery_low;
  s.failsafe_battery_critical = f.battery_critical;
  s.failsafe_land_in_s = f.land_in_s;
  s.battery_percent = f.battery_percent;
  const control::StatePredictor& prediction = c.predictor();
  s.response_identified = prediction.identifier().ready();
  s.attitude_time_constant = prediction.attitudeTimeConstant();
  s.command_latency = prediction.commandLatency();
  s.localization_latency = prediction.localizationLatency();
  return s;
}

visualization_msgs::MarkerArray toMarkers(const control::Surface& surface,
                                          const control::ControlOutput& o,
                                          const control::VehicleState& state,
                                          const ros::Time& stamp, const std::string& frame_id)
{
  using visualization_msgs::Marker;
  visualization_msgs::MarkerArray array;

  Marker patches = marker("surface", 0, Marker::TRIANGLE_LIST, stamp, frame_id);
  patches.color = color(0.2f, 0.6f, 1.0f, 0.18f);
  if (const auto* cylinder = dynamic_cast<const control::CylinderSurface*>(&surface))
  {
    const int n = 72;
    for (int i = 0; i < n; ++i)
    {
      auto at = [&](int k, double h)
      {
        const double a = 2.0 * M_PI * k / n;
        return Eigen::Vector3d(cylinder->axisPoint().x() + cylinder->radius() * std::cos(a),
                               cylinder->axisPoint().y() + cylinder->radius() * std::sin(a),
                               cylinder->axisPoint().z() + h);
      };
      addQuad(&patches, at(i, 0.0), at(i + 1, 0.0), at(i + 1, cylinder->height()),
              at(i, cylinder->height()));
    }
  }
  else if (const auto* plane = dynamic_cast<const control::PlaneSurface*>(&surface))
  {
    addPlaneQuad(&patches, *plane);
  }
  else if (const auto* tunnel = dynamic_cast<const control::TunnelSurface*>(&surface))
  {
    for (int i = 0; i < 3; ++i)
      addPlaneQuad(&patches, tunnel->subplane(i));
  }
  array.markers.push_back(patches);

  const std::set<std::string> active(o.active_edges.begin(), o.active_edges.end());
  Marker edges = marker("edges", 0, Marker::LINE_LIST, stamp, frame_id);
  edges.scale.x = 0.04;
  edges.color = color(0.9f, 0.9f, 0.9f, 1.0f);
  Marker active_edges = marker("edges", 1, Marker::LINE_LIST, stamp, frame_id);
  active_edges.scale.x = 0.08;
  active_edges.color = color(1.0f, 0.15f, 0.1f, 1.0f);
  for (const control::EdgeSegment& segment : surface.outline())
  {
    Marker& target = active.count(segment.name) ? active_edges : edges;
    target.points.push_back(toPoint(segment.from));
    target.points.push_back(toPoint(segment.to));
  }
  if (active_edges.points.empty())
    active_edges.action = Marker::DELETE;
  array.markers.push_back(edges);
  array.markers.push_back(active_edges);

  Marker reference = marker("reference", 0, Marker::SPHERE, stamp, frame_id);
  reference.pose.position = toPoint(o.xi_des);
  reference.scale.x = reference.scale.y = reference.scale.z = 0.15;
  reference.color = color(0.1f, 1.0f, 0.2f, 1.0f);
  array.markers.push_back(reference);

  Marker velocity = marker("reference", 1, Marker::ARROW, stamp, frame_id);
  velocity.points = {toPoint(o.xi_des), toPoint(o.xi_des + 2.0 * o.v_des)};
  velocity.scale.x = 0.04;
  velocity.scale.y = 0.08;
  velocity.scale.z = 0.1;
  velocity.color = color(1.0f, 0.8f, 0.1f, 1.0f);
  array.markers.push_back(velocity);

  Marker text = marker("distance", 0, Marker::TEXT_VIEW_FACING, stamp, frame_id);
  text.pose.position = toPoint(state.position + Eigen::Vector3d(0.0, 0.0, 0.6));
  text.scale.z = 0.25;
  text.color = color(1.0f, 1.0f, 1.0f, 1.0f);
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "%s  d = %.1f cm", control::toString(o.state).c_str(),
                100.0 * o.distance_to_surface_m);
  text.text = buffer;
  array.markers.push_back(text);
  return array;
}

}  // namespace ros_glue
}  // namespace surface_teleop
