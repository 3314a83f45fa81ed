// flight_evaluator: records a simulated flight for the paper's indicators (Section IV). At the
// ground-truth rate it writes the true position and velocity, the distance from the true
// position to the virtual surface (computed with the controller's own surface code) and the
// controller's status to <output_dir>/flight.csv; the surface outline goes to outline.csv.
// The trajectories go to TUM files (`t x y z qx qy qz qw`, base_link in map, the format evo
// reads): truth.tum (ground truth), estimate.tum (/state/odometry, what the controller flew on)
// and vo.tum (/vo/odometry), so the localization can be scored against the truth;
// estimate.csv adds the estimated velocity (map frame).
// scripts/flight_report.py turns them into metrics.json and the plots of Figures 9-11.
#include "surface_teleop/control/surface.h"
#include "surface_teleop/ros/controller_conversions.h"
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
#include <sstream>

namespace surface_teleop
{
class FlightEvaluatorNode
{
public:
  FlightEvaluatorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
  {
    const ros_glue::ParamReader params(pnh);
    std::string output_dir;
    params.require("output_dir", &output_dir);
    surface_ = control::makeSurface(ros_glue::readSurfaceSpec(params, "surface"));
    std::filesystem::create_directories(output_dir);
    flight_.open(output_dir + "/flight.csv");
    std::ofstream outline(output_dir + "/outline.csv");
    if (!flight_ || !outline)
      throw ros_glue::ParameterError("cannot write to parameter " + pnh.resolveName("output_dir") +
                                     " = " + output_dir);
    outline << "name,outer,x0,y0,z0,x1,y1,z1\n";
    for (const control::EdgeSegment& s : surface_->outline())
      outline << s.name << ',' << s.outer << ',' << s.from.x() << ',' << s.from.y() << ','
              << s.from.z() << ',' << s.to.x() << ',' << s.to.y() << ',' << s.to.z() << '\n';
    flight_ << "t,state,on_surface,x,y,z,vx,vy,vz,yaw,xi_des_x,xi_des_y,xi_des_z,v_des_x,v_des_y,"
               "v_des_z,v_op2,v_op3,v_f2,v_f3,subplane,active_edges,distance_true,"
               "distance_estimated,yaw_des,thrust_percent,outside_bounds\n";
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
    const control::VehicleState estimate = ros_glue::fromMessage(msg);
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
    const control::VehicleState truth = ros_glue::fromMessage(msg);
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
            << surface_->boundsExcess(truth.position) << '\n';
  }

  control::SurfacePtr surface_;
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
