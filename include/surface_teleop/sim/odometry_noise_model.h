// Stand-in for a state estimator: ground-truth odometry with white noise and a transport
// latency, until the real estimator lands (issue 3, "localization:=ground_truth"). Samples
// keep their original stamp and come out latency_s later, as a late estimate would. Seeded.
// Not thread-safe.
#pragma once

#include "surface_teleop/sim/delay_line.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace sim
{
// Same content as a nav_msgs/Odometry: pose of the body in map, twist in the body frame.
struct OdometrySample
{
  double stamp_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear_velocity_body_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_body_rad_s = Eigen::Vector3d::Zero();
};

class OdometryNoiseModel
{
public:
  struct Config
  {
    double position_noise_m = 0.01;    // per axis, standard deviation
    double velocity_noise_mps = 0.01;  // per axis
    // Per axis, small rotation: about the noise of DJI's attitude estimate (0.2 deg).
    double orientation_noise_rad = 0.003;
    // A constant tilt of the reported orientation about body x and y (an IMU mounted slightly
    // askew, the autopilot's attitude estimate off the thrust axis): the attitude-aided
    // disturbance observer must not turn it into a steady error. 0 by default: the tf the
    // stand-in publishes would carry it too, and half a degree moves a pillar seen from 7 m by
    // 6 cm; the robustness bench draws it up to 1 deg per axis.
    double orientation_bias_roll_rad = 0.0;
    double orientation_bias_pitch_rad = 0.0;
    double angular_velocity_noise_rad_s = 0.0;
    double latency_s = 0.05;
    std::uint64_t seed = 6;
  };

  explicit OdometryNoiseModel(const Config& config);

  // A ground-truth sample, received at now_s.
  void push(const OdometrySample& truth, double now_s);
  // The noisy samples whose latency has elapsed at now_s, oldest first.
  std::vector<OdometrySample> popReady(double now_s);

private:
  Eigen::Vector3d gaussian3(double sigma);

  Config config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  DelayLine<OdometrySample> delay_;
};

std::string validate(const OdometryNoiseModel::Config& config);

}  // namespace sim
}  // namespace surface_teleop
