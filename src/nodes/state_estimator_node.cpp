// state_estimator: the MAV's position, velocity and attitude in map (paper Section III) from
// the IMU, the stereo VO, the laser and the barometer, with an error-state EKF that fuses the
// late VO poses at their image time (doc/state_estimator.md). /state/odometry and the tf
// map -> base_link at the IMU rate, ~status at status_rate_hz and on every health change.
#include "surface_teleop/EstimatorStatus.h"
#include "surface_teleop/VoStatus.h"
#include "surface_teleop/estimation/state_estimator.h"
#include "surface_teleop/ros/estimation_state_estimator.h"
#include "surface_teleop/ros/param_reader.h"

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Header.h>
#include <std_msgs/UInt8.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>

namespace surface_teleop
{
class StateEstimatorNode
{
public:
  StateEstimatorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : params_(ros_glue::readStateEstimatorParams(ros_glue::ParamReader(pnh))),
      estimator_(params_.estimator)
  {
    initialize();
    odometry_pub_ = nh.advertise<nav_msgs::Odometry>(params_.odometry_topic, 10);
    status_pub_ = pnh.advertise<EstimatorStatus>("status", 10, true);
    reanchor_pub_ = pnh.advertise<std_msgs::Header>("vo_reanchor", 10);
    const ros::TransportHints fast = ros::TransportHints().tcpNoDelay();
    subscribers_ = {
        nh.subscribe(params_.imu_topic, 50, &StateEstimatorNode::onImu, this, fast),
        nh.subscribe(params_.vo_topic, 10, &StateEstimatorNode::onVo, this, fast),
        nh.subscribe(params_.vo_status_topic, 10, &StateEstimatorNode::onVoStatus, this),
        nh.subscribe(params_.laser_topic, 20, &StateEstimatorNode::onLaser, this, fast),
        nh.subscribe(params_.height_topic, 20, &StateEstimatorNode::onHeight, this, fast),
        nh.subscribe(params_.flight_status_topic, 10, &StateEstimatorNode::onFlightStatus, this)};
    if (params_.estimator.use_position_fix)
    {
      subscribers_.push_back(nh.subscribe(params_.position_fix_topic, 10,
                                          &StateEstimatorNode::onPositionFix, this, fast));
    }
    if (params_.estimator.use_attitude)
    {
      subscribers_.push_back(
          nh.subscribe(params_.attitude_topic, 20, &StateEstimatorNode::onAttitude, this, fast));
    }
    status_timer_ = nh.createTimer(ros::Duration(1.0 / params_.status_rate_hz),
                                   [this](const ros::TimerEvent&) { publishStatus(); });
    ROS_INFO(
        "state_estimator: base_link starts at (%.2f, %.2f, %.2f) m, yaw %.2f rad; floor z "
        "%.2f m; VO gate %.4f, reset after %d rejections; laser %s, barometer %s, attitude "
        "%s; tf %s",
        params_.initial_x_m, params_.initial_y_m,
        params_.initial_z_m + params_.landed_base_height_m, params_.initial_yaw_rad,
        params_.estimator.floor_z_m, params_.estimator.vo_gate_probability,
        params_.estimator.vo_reset_after_rejections, params_.estimator.use_laser ? "on" : "off",
        params_.estimator.use_baro ? "on" : "off", params_.estimator.use_attitude ? "on" : "off",
        params_.publish_tf ? "on" : "off");
  }

private:
  void initialize()
  {
    estimator_.initialize(Eigen::Vector3d(params_.initial_x_m, params_.initial_y_m,
                                          params_.initial_z_m + params_.landed_base_height_m),
                          params_.initial_yaw_rad);
    has_origin_ = false;
  }

  // Seconds since the first IMU sample: keeps the core's doubles small on wall-clock stamps.
  double toTime(const ros::Time& stamp) const
  {
    return (stamp - origin_).toSec();
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg)
  {
    if (!has_origin_)
    {
      origin_ = msg->header.stamp;
      has_origin_ = true;
    }
    else if (msg->header.stamp + ros::Duration(1.0) < last_imu_stamp_)
    {
      // The clock jumped back (a restarted simulation or bag): start again.
      ROS_WARN(
          "state_estimator: IMU time jumped back by %.2f s: re-initialising at the "
          "take-off pose",
          (last_imu_stamp_ - msg->header.stamp).toSec());
      initialize();
      origin_ = msg->header.stamp;
      has_origin_ = true;
    }
    const double t_s = toTime(msg->header.stamp);
    if (!estimator_.addImu(ros_glue::imuFromMsg(*msg, t_s)))
    {
      ROS_WARN_THROTTLE(5.0,
                        "state_estimator: IMU sample not newer than the last one: dropped "
                        "(%u so far)",
                        estimator_.counters().imu_out_of_order);
      return;
    }
    if (!last_imu_stamp_.isZero() && msg->header.stamp > last_imu_stamp_)
    {
      // A low-pass of the rate, for the covariance of the angular velocity.
      const double rate_hz = 1.0 / (msg->header.stamp - last_imu_stamp_).toSec();
      imu_rate_hz_ += 0.05 * (std::clamp(rate_hz, 1.0, 2000.0) - imu_rate_hz_);
    }
    last_imu_stamp_ = msg->header.stamp;

    nav_msgs::Odometry odometry;
    odometry.header.stamp = msg->header.stamp;
    odometry.header.frame_id = params_.map_frame;
    odometry.child_frame_id = params_.base_frame;
    ros_glue::toOdometryMsg(estimator_.state(), estimator_.angularVelocity(),
                            params_.estimator.ekf.gyro_noise_density_rad_s_sqrt_hz, imu_rate_hz_,
                            &odometry);
    odometry_pub_.publish(odometry);
    if (params_.publish_tf)
    {
      geometry_msgs::TransformStamped transform;
      ros_glue::toTransformMsg(estimator_.state(), odometry.header, params_.base_frame, &transform);
      tf_broadcaster_.sendTransform(transform);
    }
    publishStatusOnChange(t_s);
  }

  void onVo(const nav_msgs::Odometry::ConstPtr& msg)
  {
    if (!has_origin_)
      return;
    const estimation::UpdateStatus status =
        estimator_.addVoPose(ros_glue::poseFromOdometry(*msg, toTime(msg->header.stamp)));
    if (status == estimation::UpdateStatus::kReset)
    {
      ROS_WARN(
          "state_estimator: %d VO poses in a row refused by the gate while the VO reports "
          "OK: pose reset to the VO's (%u resets)",
          params_.estimator.vo_reset_after_rejections, estimator_.counters().vo_resets);
    }
    else if (status == estimation::UpdateStatus::kReanchorRequested)
    {
      ROS_WARN(
          "state_estimator: %d VO poses in a row refused by the gate while the VO reports "
          "OK: the VO is asked to re-anchor on the estimate (%u requests)",
          params_.estimator.vo_reset_after_rejections, estimator_.counters().vo_reanchor_requests);
      std_msgs::Header request;
      request.stamp = msg->header.stamp;
      request.frame_id = params_.map_frame;
      reanchor_pub_.publish(request);
    }
    else if (status == estimation::UpdateStatus::kRejectedTooOld)
    {
      ROS_WARN_THROTTLE(2.0,
                        "state_estimator: VO pose %.3f s old, beyond buffer_duration_s %.2f: "
                        "refused",
                        (last_imu_stamp_ - msg->header.stamp).toSec(),
                        params_.estimator.buffer_duration_s);
    }
    publishStatusOnChange(estimator_.time_s());
  }

  void onVoStatus(const VoStatus::ConstPtr& msg)
  {
    if (!has_origin_)
      return;
    // REINITIALIZING publishes no pose either, until it has anchored.
    estimator_.reportVoState(toTime(msg->header.stamp), msg->state != VoStatus::STATE_OK);
    publishStatusOnChange(estimator_.time_s());
  }

  void onLaser(const sensor_msgs::Range::ConstPtr& msg)
  {
    // REP 117: a range outside the sensor's own [min_range, max_range] is no reading.
    if (has_origin_ && msg->range >= msg->min_range && msg->range <= msg->max_range)
      estimator_.addLaserRange(toTime(msg->header.stamp), msg->range);
  }

  void onHeight(const std_msgs::Float32::ConstPtr& msg)
  {
    // No header on the DJI topic: stamped on arrival.
    if (has_origin_)
      estimator_.addBaroHeight(toTime(ros::Time::now()), msg->data);
  }

  void onPositionFix(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg)
  {
    if (!has_origin_)
      return;
    if (msg->header.frame_id != params_.map_frame)
    {
      ROS_ERROR_THROTTLE(5.0, "state_estimator: position fix in frame '%s', not '%s': dropped",
                         msg->header.frame_id.c_str(), params_.map_frame.c_str());
      return;
    }
    estimation::PositionFix fix;
    fix.t_s = toTime(msg->header.stamp);
    fix.position_m = Eigen::Vector3d(msg->pose.pose.position.x, msg->pose.pose.position.y,
                                     msg->pose.pose.position.z);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        fix.covariance(r, c) = msg->pose.covariance[static_cast<std::size_t>(6 * r + c)];
    if (estimator_.addPositionFix(fix) == estimation::UpdateStatus::kIgnored)
      ROS_WARN_THROTTLE(5.0,
                        "state_estimator: position fix with no direction within "
                        "position_fix_max_std_m %.2f m (or not finite): ignored",
                        params_.estimator.position_fix_max_std_m);
    publishStatusOnChange(estimator_.time_s());
  }

  void onFlightStatus(const std_msgs::UInt8::ConstPtr& msg)
  {
    constexpr std::uint8_t kOnGroundStandby = 1;
    estimator_.setOnGround(msg->data == kOnGroundStandby);
  }

  void onAttitude(const geometry_msgs::QuaternionStamped::ConstPtr& msg)
  {
    if (!has_origin_)
      return;
    Eigen::Quaterniond q;
    tf2::fromMsg(msg->quaternion, q);
    estimator_.addAttitude(toTime(msg->header.stamp), q);
  }

  // The health at now: the last IMU sample's time, or the clock when the IMU has stopped.
  double now_s() const
  {
    return has_origin_ ? std::max(estimator_.time_s(), toTime(ros::Time::now())) : 0.0;
  }

  void publishStatusOnChange(double t_s)
  {
    const estimation::Health health = estimator_.health(std::max(t_s, estimator_.time_s()));
    if (!has_published_status_ || health != last_health_)
      publishStatus();
  }

  void publishStatus()
  {
    EstimatorStatus status;
    status.header.stamp = ros::Time::now();
    status.header.frame_id = params_.map_frame;
    ros_glue::toStatusMsg(estimator_, now_s(), &status);
    const estimation::Health health = static_cast<estimation::Health>(status.health);
    if (has_published_status_ && health != last_health_)
    {
      ROS_INFO("state_estimator: health %s -> %s%s%s", estimation::healthName(last_health_),
               status.health_name.c_str(), status.reason.empty() ? "" : ": ",
               status.reason.c_str());
    }
    last_health_ = health;
    has_published_status_ = true;
    status_pub_.publish(status);
  }

  const ros_glue::StateEstimatorParams params_;
  estimation::StateEstimator estimator_;
  ros::Publisher odometry_pub_;
  ros::Publisher status_pub_;
  ros::Publisher reanchor_pub_;  // ~vo_reanchor: the VO should re-anchor on /state/odometry
  std::vector<ros::Subscriber> subscribers_;
  ros::Timer status_timer_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Time origin_;
  bool has_origin_ = false;
  ros::Time last_imu_stamp_;
  double imu_rate_hz_ = 100.0;
  estimation::Health last_health_ = estimation::Health::kLost;
  bool has_published_status_ = false;
};

}  // namespace surface_teleop

int main(int argc, char** argv)
{
  ros::init(argc, argv, "state_estimator");
  // Held outside the try: destroying the last NodeHandle shuts roscpp and its logging down,
  // which would swallow the fatal message below.
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try
  {
    surface_teleop::StateEstimatorNode node(nh, private_nh);
    ros::spin();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("state_estimator: %s", e.what());
    return 1;
  }
  return 0;
}
