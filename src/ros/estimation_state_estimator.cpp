#include "surface_teleop/ros/estimation_state_estimator.h"

#include <tf2_eigen/tf2_eigen.h>

#include <algorithm>
#include <cmath>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
namespace I = estimation::ErrorIndex;

void readEstimatorConfig(const ParamReader& params, estimation::StateEstimator::Config* config)
{
  estimation::ErrorStateEkf::Config& e = config->ekf;
  params.read("gravity_mps2", &e.gravity_mps2);
  params.read("gyro_noise_density_rad_s_sqrt_hz", &e.gyro_noise_density_rad_s_sqrt_hz);
  params.read("gyro_random_walk_rad_s2_sqrt_hz", &e.gyro_random_walk_rad_s2_sqrt_hz);
  params.read("accel_noise_density_mps2_sqrt_hz", &e.accel_noise_density_mps2_sqrt_hz);
  params.read("accel_random_walk_mps3_sqrt_hz", &e.accel_random_walk_mps3_sqrt_hz);
  params.read("baro_bias_sigma_m", &e.baro_bias_sigma_m);
  params.read("baro_bias_correlation_time_s", &e.baro_bias_correlation_time_s);
  params.read("vo_drift_random_walk_m_sqrt_s", &e.vo_drift_random_walk_m_sqrt_s);

  estimation::StateEstimator::Config& c = *config;
  params.read("initial_position_std_m", &c.initial_position_std_m);
  params.read("initial_velocity_std_mps", &c.initial_velocity_std_mps);
  params.read("initial_tilt_std_rad", &c.initial_tilt_std_rad);
  params.read("initial_yaw_std_rad", &c.initial_yaw_std_rad);
  params.read("initial_accel_bias_std_mps2", &c.initial_accel_bias_std_mps2);
  params.read("initial_gyro_bias_std_rad_s", &c.initial_gyro_bias_std_rad_s);
  params.read("leveling_samples", &c.leveling_samples);
  params.read("buffer_duration_s", &c.buffer_duration_s);
  params.read("vo_covariance_scale", &c.vo_covariance_scale);
  params.read("vo_position_std_floor_m", &c.vo_position_std_floor_m);
  params.read("vo_rotation_std_floor_rad", &c.vo_rotation_std_floor_rad);
  params.read("vo_gate_probability", &c.vo_gate_probability);
  params.read("vo_reset_after_rejections", &c.vo_reset_after_rejections);
  params.read("vo_request_reanchor", &c.vo_request_reanchor);
  params.read("vo_fuse_without_height", &c.vo_fuse_without_height);
  params.read("vo_height_sensor_window_s", &c.vo_height_sensor_window_s);
  params.read("vo_reset_covariance_scale", &c.vo_reset_covariance_scale);
  params.read("vo_noise_inflation_decay", &c.vo_noise_inflation_decay);
  params.read("vo_max_noise_inflation", &c.vo_max_noise_inflation);
  params.read("vo_timeout_s", &c.vo_timeout_s);
  params.read("lost_timeout_s", &c.lost_timeout_s);
  params.read("vo_flicker_max_losses", &c.vo_flicker_max_losses);
  params.read("vo_flicker_window_s", &c.vo_flicker_window_s);
  params.read("imu_timeout_s", &c.imu_timeout_s);
  params.read("use_laser", &c.use_laser);
  params.read("laser_noise_m", &c.laser_noise_m);
  params.read("laser_min_range_m", &c.laser_min_range_m);
  params.read("laser_max_range_m", &c.laser_max_range_m);
  params.read("laser_offset_m", &c.laser_offset_m);
  params.read("laser_max_tilt_rad", &c.laser_max_tilt_rad);
  params.read("laser_gate_probability", &c.laser_gate_probability);
  params.read("floor_z_m", &c.floor_z_m);
  params.read("use_baro", &c.use_baro);
  params.read("baro_noise_m", &c.baro_noise_m);
  params.read("baro_gate_probability", &c.baro_gate_probability);
  params.read("takeoff_z_m", &c.takeoff_z_m);
  params.read("use_zero_velocity", &c.use_zero_velocity);
  params.read("zero_velocity_std_mps", &c.zero_velocity_std_mps);
  params.read("zero_velocity_period_s", &c.zero_velocity_period_s);
  params.read("zero_velocity_gate_probability", &c.zero_velocity_gate_probability);
  params.read("zero_velocity_reset_after_rejections", &c.zero_velocity_reset_after_rejections);
  params.read("use_attitude", &c.use_attitude);
  params.read("attitude_tilt_std_rad", &c.attitude_tilt_std_rad);
  params.read("attitude_gate_probability", &c.attitude_gate_probability);
  params.read("use_position_fix", &c.use_position_fix);
  params.read("position_fix_max_std_m", &c.position_fix_max_std_m);
  params.read("position_fix_std_floor_m", &c.position_fix_std_floor_m);
  params.read("position_fix_gate_probability", &c.position_fix_gate_probability);
  params.read("position_fix_timeout_s", &c.position_fix_timeout_s);
}

void requireNonEmpty(const ParamReader& params, const std::string& name, const std::string& value)
{
  if (value.empty())
    throw ParameterError("parameter " + params.resolved(name) + " must not be empty");
}

// Rotation covariance about map's axes from the filter's local attitude error.
Eigen::Matrix<double, 6, 6> poseCovarianceInMap(const estimation::FilterState& s)
{
  Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Zero();
  T.block<3, 3>(0, 0).setIdentity();
  T.block<3, 3>(3, 3) = s.orientation.toRotationMatrix();
  Eigen::Matrix<double, 6, 6> local;
  local << s.covariance.block<3, 3>(I::kPosition, I::kPosition),
      s.covariance.block<3, 3>(I::kPosition, I::kAttitude),
      s.covariance.block<3, 3>(I::kAttitude, I::kPosition),
      s.covariance.block<3, 3>(I::kAttitude, I::kAttitude);
  return T * local * T.transpose();
}
}  // namespace

StateEstimatorParams readStateEstimatorParams(const ParamReader& params)
{
  StateEstimatorParams p;
  const std::pair<const char*, double*> pose[] = {
      {"initial_pose/x", &p.initial_x_m},
      {"initial_pose/y", &p.initial_y_m},
      {"initial_pose/z", &p.initial_z_m},
      {"initial_pose/yaw", &p.initial_yaw_rad},
      {"landed_base_height_m", &p.landed_base_height_m}};
  for (const auto& field : pose)
  {
    params.read(field.first, field.second);
    if (!std::isfinite(*field.second))
      throw ParameterError("parameter " + params.resolved(field.first) + " must be finite");
  }
  if (p.landed_base_height_m < 0.0)
    throw ParameterError("parameter " + params.resolved("landed_base_height_m") + " must be >= 0");
  params.read("publish_tf", &p.publish_tf);
  params.read("status_rate_hz", &p.status_rate_hz);
  if (!(p.status_rate_hz > 0.0 && p.status_rate_hz <= 100.0))
    throw ParameterError("parameter " + params.resolved("status_rate_hz") +
                         " must be in (0, 100] Hz");
  const std::pair<const char*, std::string*> names[] = {
      {"map_frame", &p.map_frame},
      {"base_frame", &p.base_frame},
      {"imu_topic", &p.imu_topic},
      {"vo_topic", &p.vo_topic},
      {"vo_status_topic", &p.vo_status_topic},
      {"laser_topic", &p.laser_topic},
      {"height_topic", &p.height_topic},
      {"flight_status_topic", &p.flight_status_topic},
      {"attitude_topic", &p.attitude_topic},
      {"position_fix_topic", &p.position_fix_topic},
      {"odometry_topic", &p.odometry_topic}};
  for (const auto& name : names)
  {
    params.read(name.first, name.second);
    requireNonEmpty(params, name.first, *name.second);
  }

  p.estimator.floor_z_m = p.initial_z_m;
  // height_above_takeoff is 0 where base_link stood at take-off, on its skids.
  p.estimator.takeoff_z_m = p.initial_z_m + p.landed_base_height_m;
  readEstimatorConfig(params, &p.estimator);
  const std::string why = estimation::validate(p.estimator);
  if (!why.empty())
  {
    // validate() starts with the field's name, the parameter's (the ekf/ group is flat here).
    const std::string message = why.rfind("ekf/", 0) == 0 ? why.substr(4) : why;
    throw ParameterError("parameter " + params.resolved(message.substr(0, message.find(' '))) +
                         ": " + message);
  }
  return p;
}

estimation::ImuSample imuFromMsg(const sensor_msgs::Imu& msg, double t_s)
{
  estimation::ImuSample sample;
  sample.t_s = t_s;
  tf2::fromMsg(msg.angular_velocity, sample.angular_velocity_rad_s);
  tf2::fromMsg(msg.linear_acceleration, sample.specific_force_mps2);
  return sample;
}

estimation::PoseMeasurement poseFromOdometry(const nav_msgs::Odometry& msg, double t_s)
{
  estimation::PoseMeasurement pose;
  pose.t_s = t_s;
  tf2::fromMsg(msg.pose.pose.position, pose.position_m);
  tf2::fromMsg(msg.pose.pose.orientation, pose.orientation);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c)
      pose.covariance(r, c) = msg.pose.covariance[6 * r + c];
  return pose;
}

void toOdometryMsg(const estimation::FilterState& s, const Eigen::Vector3d& angular_velocity,
                   double gyro_noise_density_rad_s_sqrt_hz, double imu_rate_hz,
                   nav_msgs::Odometry* msg)
{
  msg->pose.pose.position = tf2::toMsg(s.position_m);
  msg->pose.pose.orientation = tf2::toMsg(s.orientation);
  const Eigen::Matrix<double, 6, 6> pose_covariance = poseCovarianceInMap(s);
  const Eigen::Matrix3d R = s.orientation.toRotationMatrix();
  const Eigen::Vector3d velocity_body = R.transpose() * s.velocity_mps;
  msg->twist.twist.linear.x = velocity_body.x();
  msg->twist.twist.linear.y = velocity_body.y();
  msg->twist.twist.linear.z = velocity_body.z();
  msg->twist.twist.angular.x = angular_velocity.x();
  msg->twist.twist.angular.y = angular_velocity.y();
  msg->twist.twist.angular.z = angular_velocity.z();
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  twist_covariance.block<3, 3>(0, 0) =
      R.transpose() * s.covariance.block<3, 3>(I::kVelocity, I::kVelocity) * R;
  // One gyro sample's white noise (density / sqrt(dt)) and the bias uncertainty.
  twist_covariance.block<3, 3>(3, 3) = s.covariance.block<3, 3>(I::kGyroBias, I::kGyroBias) +
                                       gyro_noise_density_rad_s_sqrt_hz *
                                           gyro_noise_density_rad_s_sqrt_hz * imu_rate_hz *
                                           Eigen::Matrix3d::Identity();
  for (int r = 0; r < 6; ++r)
  {
    for (int c = 0; c < 6; ++c)
    {
      msg->pose.covariance[6 * r + c] = pose_covariance(r, c);
      msg->twist.covariance[6 * r + c] = twist_covariance(r, c);
    }
  }
}

void toTransformMsg(const estimation::FilterState& s, const std_msgs::Header& header,
                    const std::string& child_frame, geometry_msgs::TransformStamped* msg)
{
  msg->header = header;
  msg->child_frame_id = child_frame;
  msg->transform.translation.x = s.position_m.x();
  msg->transform.translation.y = s.position_m.y();
  msg->transform.translation.z = s.position_m.z();
  msg->transform.rotation = tf2::toMsg(s.orientation);
}

void toStatusMsg(const estimation::StateEstimator& estimator, double now_s, EstimatorStatus* msg)
{
  const estimation::Health health = estimator.health(now_s);
  msg->health = static_cast<uint8_t>(health);
  msg->health_name = estimation::healthName(health);
  msg->reason = estimator.healthReason(now_s);
  msg->vo_age_s = static_cast<float>(estimator.voAge(now_s));
  const estimation::EstimatorCounters& c = estimator.counters();
  msg->vo_updates_accepted = c.vo.accepted;
  msg->vo_updates_rejected = c.vo.rejected();
  msg->height_updates_accepted = c.laser.accepted + c.baro.accepted;
  msg->height_updates_rejected = c.laser.rejected() + c.baro.rejected();
  msg->vo_resets = c.vo_resets;
  msg->vo_fused_without_height = c.vo_fused_without_height;
  msg->vo_reanchor_requests = c.vo_reanchor_requests;
  msg->zero_velocity_resets = c.zero_velocity_resets;
  msg->position_fixes_accepted = c.position_fix.accepted;
  msg->position_fixes_rejected = c.position_fix.rejected();
  const estimation::FilterState& s = estimator.state();
  msg->vo_drift_m.x = s.vo_drift_m.x();
  msg->vo_drift_m.y = s.vo_drift_m.y();
  msg->vo_drift_m.z = s.vo_drift_m.z();
  msg->position_std_m.x = std::sqrt(s.covariance(I::kPosition, I::kPosition));
  msg->position_std_m.y = std::sqrt(s.covariance(I::kPosition + 1, I::kPosition + 1));
  msg->position_std_m.z = std::sqrt(s.covariance(I::kPosition + 2, I::kPosition + 2));
  msg->velocity_std_mps =
      static_cast<float>(std::sqrt(s.covariance.diagonal().segment<3>(I::kVelocity).maxCoeff()));
}

}  // namespace ros_glue
}  // namespace surface_teleop
