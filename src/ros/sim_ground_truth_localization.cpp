#include "surface_teleop/ros/sim_ground_truth_localization.h"

#include "surface_teleop/ros/sim_params.h"

#include <geometry_msgs/TransformStamped.h>

#include <cmath>

namespace surface_teleop
{
namespace ros_glue
{
GroundTruthLocalization::GroundTruthLocalization(const ros::NodeHandle& nh,
                                                 const ros::NodeHandle& private_nh)
  : nh_(nh)
{
  const ParamReader params(private_nh);
  config_ = readOdometryNoiseConfig(params);
  throwIfInvalid(params, sim::validate(config_));
  params.read("publish_tf", &publish_tf_);
  model_ = std::make_unique<sim::OdometryNoiseModel>(config_);

  odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("/state/odometry", 10);
  ground_truth_sub_ =
      nh_.subscribe("/sim/ground_truth/odometry", 10, &GroundTruthLocalization::onGroundTruth, this,
                    ros::TransportHints().tcpNoDelay());
  blackout_sub_ =
      nh_.subscribe("/sim/odometry_blackout", 1, &GroundTruthLocalization::onBlackout, this);
  ROS_INFO("ground_truth_localization: %.3f m position noise, %.3f s latency",
           config_.position_noise_m, config_.latency_s);
}

void GroundTruthLocalization::onBlackout(const std_msgs::Float64& msg)
{
  if (!std::isfinite(msg.data) || msg.data < 0.0 || msg.data > 600.0)
  {
    ROS_ERROR("ground_truth_localization: odometry blackout of %f s refused (must be in [0, 600])",
              msg.data);
    return;
  }
  blackout_from_s_ = ros::Time::now().toSec();
  blackout_until_s_ = blackout_from_s_ + msg.data;
  ROS_WARN("ground_truth_localization: no odometry for %.2f s", msg.data);
}

void GroundTruthLocalization::onGroundTruth(const nav_msgs::Odometry::ConstPtr& msg)
{
  sim::OdometrySample truth;
  truth.stamp_s = msg->header.stamp.toSec();
  const auto& p = msg->pose.pose.position;
  const auto& q = msg->pose.pose.orientation;
  const auto& v = msg->twist.twist.linear;
  const auto& w = msg->twist.twist.angular;
  truth.position_m = Eigen::Vector3d(p.x, p.y, p.z);
  truth.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
  truth.linear_velocity_body_mps = Eigen::Vector3d(v.x, v.y, v.z);
  truth.angular_velocity_body_rad_s = Eigen::Vector3d(w.x, w.y, w.z);
  model_->push(truth, truth.stamp_s);

  for (const sim::OdometrySample& out : model_->popReady(truth.stamp_s))
  {
    if (out.stamp_s >= blackout_from_s_ && out.stamp_s < blackout_until_s_)
      continue;
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time(out.stamp_s);  // when it was true, not when it arrives
    odom.header.frame_id = msg->header.frame_id;
    odom.child_frame_id = msg->child_frame_id;
    odom.pose.pose.position.x = out.position_m.x();
    odom.pose.pose.position.y = out.position_m.y();
    odom.pose.pose.position.z = out.position_m.z();
    odom.pose.pose.orientation.w = out.orientation.w();
    odom.pose.pose.orientation.x = out.orientation.x();
    odom.pose.pose.orientation.y = out.orientation.y();
    odom.pose.pose.orientation.z = out.orientation.z();
    odom.twist.twist.linear.x = out.linear_velocity_body_mps.x();
    odom.twist.twist.linear.y = out.linear_velocity_body_mps.y();
    odom.twist.twist.linear.z = out.linear_velocity_body_mps.z();
    odom.twist.twist.angular.x = out.angular_velocity_body_rad_s.x();
    odom.twist.twist.angular.y = out.angular_velocity_body_rad_s.y();
    odom.twist.twist.angular.z = out.angular_velocity_body_rad_s.z();
    // Row-major 6x6 (x, y, z, rot x, rot y, rot z): the configured noise on the diagonal.
    for (int i = 0; i < 3; ++i)
    {
      odom.pose.covariance[i * 7] = config_.position_noise_m * config_.position_noise_m;
      odom.pose.covariance[(i + 3) * 7] =
          config_.orientation_noise_rad * config_.orientation_noise_rad;
      odom.twist.covariance[i * 7] = config_.velocity_noise_mps * config_.velocity_noise_mps;
      odom.twist.covariance[(i + 3) * 7] =
          config_.angular_velocity_noise_rad_s * config_.angular_velocity_noise_rad_s;
    }
    odometry_pub_.publish(odom);

    if (publish_tf_)
    {
      geometry_msgs::TransformStamped tf;
      tf.header = odom.header;
      tf.child_frame_id = odom.child_frame_id;
      tf.transform.translation.x = out.position_m.x();
      tf.transform.translation.y = out.position_m.y();
      tf.transform.translation.z = out.position_m.z();
      tf.transform.rotation = odom.pose.pose.orientation;
      tf_broadcaster_.sendTransform(tf);
    }
  }
}

}  // namespace ros_glue
}  // namespace surface_teleop
