// Checks the state_estimator node on the running m100_sim: a fake VO made of the ground truth
// (20 Hz, 60 ms late, 1 cm and 0.5 deg noise, VoStatus OK) feeds it; after a take-off through
// /dji_sdk/drone_task_control, /state/odometry must come at the IMU rate, within 5 cm of the
// truth, with the matching tf; with the VO stopped the health goes DEGRADED within 0.5 s, LOST
// after lost_timeout_s, and OK again when it resumes. The tests run in order on one flight.
// Time is sim time (/clock from m100_sim).
#include "surface_teleop/DroneTaskControl.h"
#include "surface_teleop/EstimatorStatus.h"
#include "surface_teleop/VoStatus.h"

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/UInt8.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Geometry>

#include <cmath>
#include <deque>
#include <functional>
#include <map>
#include <random>
#include <vector>

namespace
{
using surface_teleop::EstimatorStatus;

constexpr double kVoDelay_s = 0.06;
constexpr double kVoPeriod_s = 0.05;
constexpr double kVoPositionNoise_m = 0.01;
const double kVoRotationNoise_rad = 0.5 * M_PI / 180.0;

class EstimatorProbe
{
public:
  EstimatorProbe() : tf_listener_(tf_buffer_)
  {
    vo_pub_ = nh_.advertise<nav_msgs::Odometry>("/vo/odometry", 10);
    vo_status_pub_ = nh_.advertise<surface_teleop::VoStatus>("/stereo_odometry/status", 10);
    truth_sub_ = nh_.subscribe("/sim/ground_truth/odometry", 100, &EstimatorProbe::onTruth, this);
    odometry_sub_ = nh_.subscribe("/state/odometry", 200, &EstimatorProbe::onOdometry, this);
    status_sub_ = nh_.subscribe("/state_estimator/status", 50, &EstimatorProbe::onStatus, this);
    flight_status_sub_ =
        nh_.subscribe("/dji_sdk/flight_status", 10, &EstimatorProbe::onFlightStatus, this);
    task_ = nh_.serviceClient<surface_teleop::DroneTaskControl>("/dji_sdk/drone_task_control");
  }

  // Spins (and releases the late VO messages) until predicate() holds or timeout_s of sim
  // time pass; true when it held.
  bool waitFor(const std::function<bool()>& predicate, double timeout_s)
  {
    ros::Time start;
    while (ros::ok())
    {
      ros::spinOnce();
      releaseVo();
      if (predicate())
        return true;
      const ros::Time now = ros::Time::now();
      if (!now.isZero())
      {
        if (start.isZero())
          start = now;
        else if ((now - start).toSec() > timeout_s)
          return false;
      }
      ros::WallDuration(0.0005).sleep();
    }
    return false;
  }
  void wait(double duration_s)
  {
    waitFor([] { return false; }, duration_s);
  }

  bool takeOff()
  {
    if (!task_.waitForExistence(ros::Duration(10.0)))
      return false;
    surface_teleop::DroneTaskControl srv;
    srv.request.task = 4;
    return task_.call(srv) && srv.response.result;
  }

  void setVo(bool on)
  {
    vo_on_ = on;
  }

  // Odometry statistics over the messages stamped in [from, to).
  struct Window
  {
    int messages = 0;
    double max_error_m = 0.0;
    double rms_error_m = 0.0;
    double velocity_rms_error_mps = 0.0;  // twist.linear, both in base_link
    double angular_rms_error_rad_s = 0.0;
    int matched = 0;
  };
  Window window(const ros::Time& from, const ros::Time& to) const
  {
    Window w;
    double sum_sq = 0.0;
    double velocity_sq = 0.0;
    double angular_sq = 0.0;
    for (const auto& entry : odometry_)
    {
      if (entry.first < from || !(entry.first < to))
        continue;
      ++w.messages;
      const auto truth = truth_.find(entry.first);
      if (truth == truth_.end())
        continue;
      const double error = (entry.second.position - truth->second.position).norm();
      w.max_error_m = std::max(w.max_error_m, error);
      sum_sq += error * error;
      velocity_sq += (entry.second.velocity - truth->second.velocity).squaredNorm();
      angular_sq += (entry.second.angular - truth->second.angular).squaredNorm();
      ++w.matched;
    }
    if (w.matched > 0)
    {
      w.rms_error_m = std::sqrt(sum_sq / w.matched);
      w.velocity_rms_error_mps = std::sqrt(velocity_sq / w.matched);
      w.angular_rms_error_rad_s = std::sqrt(angular_sq / w.matched);
    }
    return w;
  }

  bool hasOdometry() const
  {
    return !odometry_.empty();
  }
  int flightStatus() const
  {
    return flight_status_;
  }
  bool hasStatus() const
  {
    return has_status_;
  }
  const EstimatorStatus& status() const
  {
    return status_;
  }
  ros::Time lastVoStamp() const
  {
    return last_vo_stamp_;
  }
  const nav_msgs::Odometry& lastOdometry() const
  {
    return last_odometry_;
  }
  const tf2_ros::Buffer& tf() const
  {
    return tf_buffer_;
  }
  // The estimate published for `stamp`, if any.
  bool odometryAt(const ros::Time& stamp, Eigen::Vector3d* position) const
  {
    const auto it = odometry_.find(stamp);
    if (it == odometry_.end())
      return false;
    *position = it->second.position;
    return true;
  }

private:
  // Position in map, linear and angular velocity in base_link.
  struct Sample
  {
    Eigen::Vector3d position;
    Eigen::Vector3d velocity;
    Eigen::Vector3d angular;
  };
  static Sample sampleOf(const nav_msgs::Odometry& msg)
  {
    Sample s;
    tf2::fromMsg(msg.pose.pose.position, s.position);
    tf2::fromMsg(msg.twist.twist.linear, s.velocity);
    tf2::fromMsg(msg.twist.twist.angular, s.angular);
    return s;
  }

  struct Pending
  {
    ros::Time release;
    nav_msgs::Odometry odometry;
    surface_teleop::VoStatus status;
  };

  void onTruth(const nav_msgs::Odometry& msg)
  {
    truth_[msg.header.stamp] = sampleOf(msg);
    const Eigen::Vector3d p = truth_[msg.header.stamp].position;
    if (!vo_on_ || (!last_vo_stamp_.isZero() &&
                    (msg.header.stamp - last_vo_stamp_).toSec() < kVoPeriod_s - 1e-4))
      return;
    last_vo_stamp_ = msg.header.stamp;
    Pending pending;
    pending.release = msg.header.stamp + ros::Duration(kVoDelay_s);
    pending.odometry = msg;
    pending.odometry.child_frame_id = "base_link";
    const Eigen::Vector3d noise(normal_(rng_), normal_(rng_), normal_(rng_));
    pending.odometry.pose.pose.position =
        tf2::toMsg(Eigen::Vector3d(p + kVoPositionNoise_m * noise));
    Eigen::Quaterniond q;
    tf2::fromMsg(msg.pose.pose.orientation, q);
    const Eigen::Vector3d rotation(normal_(rng_), normal_(rng_), normal_(rng_));
    const double angle = kVoRotationNoise_rad * rotation.norm();
    q = Eigen::AngleAxisd(angle, rotation.normalized()) * q;
    pending.odometry.pose.pose.orientation = tf2::toMsg(q);
    pending.odometry.pose.covariance.fill(0.0);
    for (int i = 0; i < 3; ++i)
    {
      pending.odometry.pose.covariance[7 * i] = kVoPositionNoise_m * kVoPositionNoise_m;
      pending.odometry.pose.covariance[7 * (i + 3)] = kVoRotationNoise_rad * kVoRotationNoise_rad;
    }
    pending.status.header = msg.header;
    pending.status.state = surface_teleop::VoStatus::STATE_OK;
    pending.status.state_name = "OK";
    pending_.push_back(pending);
    // Keep 20 s of truth.
    while (!truth_.empty() && (msg.header.stamp - truth_.begin()->first).toSec() > 20.0)
      truth_.erase(truth_.begin());
  }

  void releaseVo()
  {
    const ros::Time now = ros::Time::now();
    while (!pending_.empty() && pending_.front().release <= now)
    {
      vo_pub_.publish(pending_.front().odometry);
      vo_status_pub_.publish(pending_.front().status);
      pending_.pop_front();
    }
  }

  void onOdometry(const nav_msgs::Odometry& msg)
  {
    odometry_[msg.header.stamp] = sampleOf(msg);
    last_odometry_ = msg;
    while (!odometry_.empty() && (msg.header.stamp - odometry_.begin()->first).toSec() > 20.0)
      odometry_.erase(odometry_.begin());
  }

  void onStatus(const EstimatorStatus& msg)
  {
    status_ = msg;
    has_status_ = true;
  }

  void onFlightStatus(const std_msgs::UInt8& msg)
  {
    flight_status_ = msg.data;
  }

  ros::NodeHandle nh_;
  ros::Publisher vo_pub_;
  ros::Publisher vo_status_pub_;
  ros::Subscriber truth_sub_;
  ros::Subscriber odometry_sub_;
  ros::Subscriber status_sub_;
  ros::Subscriber flight_status_sub_;
  ros::ServiceClient task_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  std::mt19937 rng_{42};
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool vo_on_ = true;
  ros::Time last_vo_stamp_;
  std::deque<Pending> pending_;
  std::map<ros::Time, Sample> truth_;
  std::map<ros::Time, Sample> odometry_;
  nav_msgs::Odometry last_odometry_;
  EstimatorStatus status_;
  bool has_status_ = false;
  int flight_status_ = -1;
};

EstimatorProbe* probe = nullptr;
}  // namespace

TEST(StateEstimatorNode, FlyingOnTheFakeVoTheEstimateComesAtTheImuRateAndTracksTheTruth)
{
  ASSERT_TRUE(probe->waitFor([] { return probe->hasOdometry() && probe->hasStatus(); }, 15.0))
      << "no /state/odometry or /state_estimator/status";
  // On the ground, then a take-off to 1.2 m.
  probe->wait(2.0);
  ASSERT_TRUE(probe->takeOff());
  ASSERT_TRUE(probe->waitFor([] { return probe->flightStatus() == 3; }, 10.0))
      << "the take-off did not end in IN_AIR_STANDBY";
  probe->wait(1.0);
  const ros::Time from = ros::Time::now();
  probe->wait(5.0);
  const ros::Time to = ros::Time::now() - ros::Duration(0.1);

  const EstimatorProbe::Window w = probe->window(from, to);
  const double rate_hz = w.messages / (to - from).toSec();
  std::printf(
      "[ figures  ] /state/odometry %.1f Hz; error vs truth: position RMS %.2f cm, max "
      "%.2f cm; body velocity RMS %.2f cm/s; angular velocity RMS %.4f rad/s; over %d "
      "samples\n",
      rate_hz, 100 * w.rms_error_m, 100 * w.max_error_m, 100 * w.velocity_rms_error_mps,
      w.angular_rms_error_rad_s, w.matched);
  EXPECT_GE(rate_hz, 95.0);
  EXPECT_GT(w.matched, w.messages / 2);
  // The twist is in base_link like the truth's: with the 0.7 rad yaw of the launch a twist in
  // map would be off by most of the drift speed.
  EXPECT_LT(w.velocity_rms_error_mps, 0.05);
  EXPECT_LT(w.angular_rms_error_rad_s, 0.02);
  EXPECT_LT(w.max_error_m, 0.05);
  EXPECT_EQ(probe->status().health, EstimatorStatus::HEALTH_OK) << probe->status().reason;
  EXPECT_GT(probe->status().vo_updates_accepted, 100u);

  const nav_msgs::Odometry& odometry = probe->lastOdometry();
  EXPECT_EQ(odometry.header.frame_id, "map");
  EXPECT_EQ(odometry.child_frame_id, "base_link");
  // The tf carries the same pose as the odometry of its stamp.
  geometry_msgs::TransformStamped transform;
  ASSERT_NO_THROW(transform = probe->tf().lookupTransform("map", "base_link", ros::Time(0)));
  Eigen::Vector3d estimated;
  // The tf may reach the probe before the odometry message of the same stamp.
  ASSERT_TRUE(
      probe->waitFor([&] { return probe->odometryAt(transform.header.stamp, &estimated); }, 2.0));
  Eigen::Vector3d translation;
  tf2::fromMsg(transform.transform.translation, translation);
  EXPECT_LT((translation - estimated).norm(), 1e-6);
}

TEST(StateEstimatorNode, WithoutVoTheHealthDegradesThenIsLostThenRecovers)
{
  probe->setVo(false);
  const ros::Time stopped = ros::Time::now();
  const ros::Time last_vo = probe->lastVoStamp();
  ASSERT_TRUE(probe->waitFor(
      [] { return probe->status().health == EstimatorStatus::HEALTH_DEGRADED; }, 0.5))
      << "health " << probe->status().health_name << " 0.5 s after the VO stopped";
  std::printf("[ figures  ] DEGRADED %.2f s after the VO stopped (%.2f s after its last image)\n",
              (ros::Time::now() - stopped).toSec(), (ros::Time::now() - last_vo).toSec());
  ASSERT_TRUE(
      probe->waitFor([] { return probe->status().health == EstimatorStatus::HEALTH_LOST; }, 4.0));
  const double lost_after_s = (ros::Time::now() - last_vo).toSec();
  std::printf("[ figures  ] LOST %.2f s after the last VO image\n", lost_after_s);
  EXPECT_GT(lost_after_s, 2.9);
  EXPECT_LT(lost_after_s, 3.3);

  probe->setVo(true);
  const ros::Time resumed = ros::Time::now();
  ASSERT_TRUE(
      probe->waitFor([] { return probe->status().health == EstimatorStatus::HEALTH_OK; }, 1.0))
      << "health " << probe->status().health_name
      << " 1 s after the VO resumed: " << probe->status().reason;
  std::printf("[ figures  ] OK %.2f s after the VO resumed (%u VO resets)\n",
              (ros::Time::now() - resumed).toSec(), probe->status().vo_resets);
  probe->wait(1.0);
  const EstimatorProbe::Window w =
      probe->window(ros::Time::now() - ros::Duration(0.6), ros::Time::now() - ros::Duration(0.1));
  EXPECT_LT(w.max_error_m, 0.05);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "state_estimator_node_test");
  EstimatorProbe estimator_probe;
  probe = &estimator_probe;
  return RUN_ALL_TESTS();
}
