// flight_evaluator: records a simulated flight for the paper's indicators (Section IV). At the
// ground-truth rate it writes the true position and velocity, the distance from the true
// position to the virtual surface and the controller's status to <output_dir>/flight.csv. The
// distance comes from the evaluator's own geometry and surface-file parser (src/evaluation/),
// not the controller's: a bug there shows as a gap between distance_true and
// distance_estimated instead of cancelling out. The surface outline goes to outline.csv, the
// tunnel's plane crossings (each counted once) to crossings.csv.
// The trajectories go to TUM files (`t x y z qx qy qz qw`, base_link in map, the format evo
// reads): truth.tum (ground truth), estimate.tum (/state/odometry, what the controller flew on)
// and vo.tum (/vo/odometry), so the localization can be scored against the truth;
// estimate.csv adds the estimated velocity (map frame).
// scripts/flight_report.py turns them into metrics.json and the plots of Figures 9-11.
#include "surface_teleop/evaluation/crossing_counter.h"
#include "surface_teleop/evaluation/reference_surface.h"
#include "surface_teleop/ros/param_reader.h"

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <surface_teleop/ControllerStatus.h>

#include <Eigen/Geometry>
#include <filesystem>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

namespace surface_teleop
{
namespace
{
struct OdometryState
{
  double stamp_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // map
  double yaw_rad = 0.0;
};

// nav_msgs/Odometry: pose of child in header frame, twist in the child frame (base_link).
OdometryState fromOdometry(const nav_msgs::Odometry& msg)
{
  const auto& p = msg.pose.pose.position;
  const auto& q = msg.pose.pose.orientation;
  const auto& v = msg.twist.twist.linear;
  const Eigen::Quaterniond q_map_base = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized();
  OdometryState s;
  s.stamp_s = msg.header.stamp.toSec();
  s.position = Eigen::Vector3d(p.x, p.y, p.z);
  s.velocity = q_map_base * Eigen::Vector3d(v.x, v.y, v.z);
  const Eigen::Matrix3d r = q_map_base.toRotationMatrix();
  s.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  return s;
}

std::string json(const Eigen::Vector3d& v)
{
  std::ostringstream out;
  out << std::setprecision(12) << '[' << v.x() << ", " << v.y() << ", " << v.z() << ']';
  return out.str();
}

}  // namespace

class FlightEvaluatorNode
{
public:
  FlightEvaluatorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
  {
    const ros_glue::ParamReader params(pnh);
    std::string output_dir, surface_file;
    params.require("output_dir", &output_dir);
    params.require("surface_file", &surface_file);
    evaluation::CrossingCounter::Config crossing;
    params.read("crossing_min_dwell_s", &crossing.min_dwell_s);
    if (!(crossing.min_dwell_s >= 0.0) || !(crossing.min_dwell_s <= 10.0))
      throw ros_glue::ParameterError("parameter " + params.resolved("crossing_min_dwell_s") +
                                     " must be in [0, 10] s");
    crossings_ = evaluation::CrossingCounter(crossing);
    try
    {
      surface_.emplace(evaluation::loadSurfaceFile(surface_file));
    }
    catch (const std::invalid_argument& e)
    {
      throw ros_glue::ParameterError("parameter " + params.resolved("surface_file") + ": " +
                                     e.what());
    }
    params.warnUnusedParameters();
    std::filesystem::create_directories(output_dir);
    flight_.open(output_dir + "/flight.csv");
    crossings_csv_.open(output_dir + "/crossings.csv");
    std::ofstream outline(output_dir + "/outline.csv");
    std::ofstream surface_json(output_dir + "/surface.json");
    if (!flight_ || !outline || !crossings_csv_ || !surface_json)
      throw ros_glue::ParameterError("cannot write to parameter " + pnh.resolveName("output_dir") +
                                     " = " + output_dir);
    writeSurface(surface_json);
    // The tunnel frame's coordinates (a: along the axis, l: lateral, h: height) draw the
    // section view whatever the tunnel's heading.
    outline << "name,outer,x0,y0,z0,x1,y1,z1,a0,l0,h0,a1,l1,h1\n";
    for (const evaluation::OutlineSegment& s : surface_->outline())
    {
      const Eigen::Vector3d f0 = surface_->tunnelFrame(s.from);
      const Eigen::Vector3d f1 = surface_->tunnelFrame(s.to);
      outline << s.name << ',' << s.outer << ',' << s.from.x() << ',' << s.from.y() << ','
              << s.from.z() << ',' << s.to.x() << ',' << s.to.y() << ',' << s.to.z() << ','
              << f0.x() << ',' << f0.y() << ',' << f0.z() << ',' << f1.x() << ',' << f1.y() << ','
              << f1.z() << '\n';
    }
    crossings_csv_ << "start_s,confirmed_s,from,to\n" << std::fixed << std::setprecision(4);
    flight_ << "t,state,on_surface,x,y,z,vx,vy,vz,yaw,xi_des_x,xi_des_y,xi_des_z,v_des_x,v_des_y,"
               "v_des_z,v_op2,v_op3,v_f2,v_f3,subplane,active_edges,distance_true,"
               "distance_estimated,yaw_des,thrust_percent,outside_bounds,along,lateral,height,"
               "nearest_patch,status_age,wall_t,response_identified,attitude_time_constant,"
               "command_latency\n";
    for (const char* name : {"truth", "estimate", "vo"})
    {
      tum_[name].open(output_dir + "/" + name + ".tum");
      tum_[name] << std::fixed << std::setprecision(6);
    }
    flight_.precision(6);
    estimate_csv_.open(output_dir + "/estimate.csv");
    estimate_csv_ << "t,x,y,z,vx,vy,vz\n" << std::fixed << std::setprecision(6);
    estimate_sub_ = nh.subscribe("/state/odometry", 200, &FlightEvaluatorNode::onEstimate, this);
    vo_sub_ = nh.subscribe<nav_msgs::Odometry>(
        "/vo/odometry", 50, [this](const nav_msgs::OdometryConstPtr& m) { writeTum("vo", *m); });
    truth_sub_ =
        nh.subscribe("/sim/ground_truth/odometry", 50, &FlightEvaluatorNode::onTruth, this);
    status_sub_ =
        nh.subscribe("/surface_controller/status", 50, &FlightEvaluatorNode::onStatus, this);
    ROS_INFO("flight_evaluator: recording to %s/flight.csv", output_dir.c_str());
  }

private:
  void writeSurface(std::ostream& out) const
  {
    const evaluation::SurfaceDescription& d = surface_->description();
    out << std::setprecision(12) << "{\"type\": \"" << d.type << "\", \"point\": " << json(d.point)
        << ", \"radius\": " << d.radius_m << ", \"height\": " << d.height_m
        << ", \"u1\": " << json(d.u1) << ", \"u2\": " << json(d.u2)
        << ", \"width1\": " << d.width1_m << ", \"width2\": " << d.width2_m
        << ", \"u_axis\": " << json(d.u_axis) << ", \"length\": " << d.length_m
        << ", \"width_bottom\": " << d.width_bottom_m << ", \"width_top\": " << d.width_top_m
        << "}\n";
  }

  void onStatus(const ControllerStatus& msg)
  {
    status_ = msg;
    has_status_ = true;
  }

  void writeTum(const std::string& name, const nav_msgs::Odometry& msg)
  {
    const auto& p = msg.pose.pose.position;
    const auto& q = msg.pose.pose.orientation;
    tum_[name] << msg.header.stamp.toSec() << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << q.x
               << ' ' << q.y << ' ' << q.z << ' ' << q.w << '\n';
  }

  void onEstimate(const nav_msgs::Odometry& msg)
  {
    writeTum("estimate", msg);
    const OdometryState estimate = fromOdometry(msg);
    estimate_csv_ << estimate.stamp_s << ',' << estimate.position.x() << ','
                  << estimate.position.y() << ',' << estimate.position.z() << ','
                  << estimate.velocity.x() << ',' << estimate.velocity.y() << ','
                  << estimate.velocity.z() << '\n';
  }

  void onTruth(const nav_msgs::Odometry& msg)
  {
    writeTum("truth", msg);
    if (!has_status_)
      return;
    const OdometryState truth = fromOdometry(msg);
    if (const auto c = crossings_.add(truth.stamp_s, status_.active_subplane))
      crossings_csv_ << c->start_s << ',' << c->confirmed_s << ',' << c->from << ',' << c->to
                     << std::endl;
    const Eigen::Vector3d local = surface_->tunnelFrame(truth.position);
    std::ostringstream edges;
    for (size_t i = 0; i < status_.active_edges.size(); ++i)
      edges << (i ? "|" : "") << status_.active_edges[i];
    const auto& s = status_;
    flight_ << truth.stamp_s << ',' << int(s.state) << ',' << int(s.on_surface) << ','
            << truth.position.x() << ',' << truth.position.y() << ',' << truth.position.z() << ','
            << truth.velocity.x() << ',' << truth.velocity.y() << ',' << truth.velocity.z() << ','
            << truth.yaw_rad << ',' << s.xi_des.x << ',' << s.xi_des.y << ',' << s.xi_des.z << ','
            << s.v_des.x << ',' << s.v_des.y << ',' << s.v_des.z << ',' << s.v_operator_2 << ','
            << s.v_operator_3 << ',' << s.v_filtered_2 << ',' << s.v_filtered_3 << ','
            << int(s.active_subplane) << ',' << edges.str() << ','
            << surface_->distance(truth.position) << ',' << s.distance_to_surface << ','
            << s.yaw_des << ',' << s.thrust_cmd_percent << ','
            << surface_->boundsExcess(truth.position) << ',' << local.x() << ',' << local.y() << ','
            << local.z() << ',' << surface_->nearestPatch(truth.position) << ','
            << truth.stamp_s - s.header.stamp.toSec() << ',' << std::setprecision(15)
            << ros::WallTime::now().toSec() << std::setprecision(6) << ','
            << int(s.response_identified) << ',' << s.attitude_time_constant << ','
            << s.command_latency << '\n';
  }

  std::optional<evaluation::ReferenceSurface> surface_;
  evaluation::CrossingCounter crossings_;
  std::ofstream crossings_csv_;
  std::ofstream flight_;
  std::map<std::string, std::ofstream> tum_;
  std::ofstream estimate_csv_;
  ros::Subscriber truth_sub_, status_sub_, estimate_sub_, vo_sub_;
  ControllerStatus status_;
  bool has_status_ = false;
};

}  // namespace surface_teleop

int main(int argc, char** argv)
{
  ros::init(argc, argv, "flight_evaluator");
  // Held outside the try: destroying the last NodeHandle shuts roscpp down, and its logging
  // with it, which would swallow the fatal message below.
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try
  {
    surface_teleop::FlightEvaluatorNode node(nh, pnh);
    ros::spin();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("flight_evaluator: %s", e.what());
    return 1;
  }
  return 0;
}
