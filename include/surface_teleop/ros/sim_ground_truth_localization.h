// Stand-in for the state estimator: republishes /sim/ground_truth/odometry as /state/odometry
// and the tf map -> base_link, through sim::OdometryNoiseModel (noise and latency). The
// latency is counted in ground-truth stamps, so it holds at any real_time_factor.
// /sim/odometry_blackout (std_msgs/Float64, seconds) drops the odometry and the tf that were
// true during the next that many seconds: a localization loss without rendering a camera.
// One spinner thread.
#pragma once

#include "surface_teleop/sim/odometry_noise_model.h"

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>

namespace surface_teleop
{
namespace ros_glue
{
class GroundTruthLocalization
{
public:
  // Reads and checks the parameters; throws ParameterError naming a bad one.
  GroundTruthLocalization(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

private:
  void onGroundTruth(const nav_msgs::Odometry::ConstPtr& msg);
  void onBlackout(const std_msgs::Float64& msg);

  ros::NodeHandle nh_;
  sim::OdometryNoiseModel::Config config_;
  std::unique_ptr<sim::OdometryNoiseModel> model_;
  bool publish_tf_ = true;
  ros::Subscriber ground_truth_sub_, blackout_sub_;
  double blackout_from_s_ = 0.0, blackout_until_s_ = 0.0;  // ground-truth stamps
  ros::Publisher odometry_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
};

}  // namespace ros_glue
}  // namespace surface_teleop
