// ROS glue of the state_estimator node: rosparams -> StateEstimator::Config, sensor messages ->
// the core's measurements, the core's state -> nav_msgs/Odometry, tf and EstimatorStatus.
// Plain functions, thread-safe (readStateEstimatorParams reads the parameter server, at
// start-up only).
#pragma once

#include "surface_teleop/EstimatorStatus.h"
#include "surface_teleop/estimation/state_estimator.h"
#include "surface_teleop/ros/param_reader.h"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>

#include <string>

namespace surface_teleop
{
namespace ros_glue
{
struct StateEstimatorParams
{
  // The take-off pose (the mission's initial pose): z is the floor's under base_link, which
  // stands landed_base_height_m above it on the skids (as m100_sim's initial_pose).
  double initial_x_m = 0.0;
  double initial_y_m = 0.0;
  double initial_z_m = 0.0;
  double initial_yaw_rad = 0.0;
  double landed_base_height_m = 0.148;
  bool publish_tf = true;
  double status_rate_hz = 10.0;
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  std::string imu_topic = "/dji_sdk/imu";
  std::string vo_topic = "/vo/odometry";
  std::string vo_status_topic = "/stereo_odometry/status";
  std::string laser_topic = "/laser_height";
  std::string height_topic = "/dji_sdk/height_above_takeoff";
  std::string flight_status_topic = "/dji_sdk/flight_status";
  std::string attitude_topic = "/dji_sdk/attitude";
  std::string position_fix_topic = "/structure/position_fix";
  std::string odometry_topic = "/state/odometry";
  // floor_z_m and takeoff_z_m (the barometer's zero) default to initial_z_m.
  estimation::StateEstimator::Config estimator;
};

// Reads every parameter of the private NodeHandle (names = the fields' names; initial_pose/x,
// y, z, yaw); throws ParameterError naming the first bad one.
StateEstimatorParams readStateEstimatorParams(const ParamReader& params);

estimation::ImuSample imuFromMsg(const sensor_msgs::Imu& msg, double t_s);

// The pose and its 6x6 covariance (row-major x y z rotx roty rotz) of a VO odometry message.
estimation::PoseMeasurement poseFromOdometry(const nav_msgs::Odometry& msg, double t_s);

// The estimate as nav_msgs/Odometry: pose in map with its covariance (rotation about map's
// axes), twist in the child frame (base_link): velocity R^T v, bias-corrected gyro rate.
void toOdometryMsg(const estimation::FilterState& state, const Eigen::Vector3d& angular_velocity,
                   double gyro_noise_density_rad_s_sqrt_hz, double imu_rate_hz,
                   nav_msgs::Odometry* msg);

void toTransformMsg(const estimation::FilterState& state, const std_msgs::Header& header,
                    const std::string& child_frame, geometry_msgs::TransformStamped* msg);

void toStatusMsg(const estimation::StateEstimator& estimator, double now_s, EstimatorStatus* msg);

}  // namespace ros_glue
}  // namespace surface_teleop
