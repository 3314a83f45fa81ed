#include "surface_teleop/sim/odometry_noise_model.h"

#include "config_check.h"

#include <cmath>

namespace surface_teleop
{
namespace sim
{
OdometryNoiseModel::OdometryNoiseModel(const Config& config)
  : config_(config), rng_(config.seed), delay_(config.latency_s)
{
}

Eigen::Vector3d OdometryNoiseModel::gaussian3(double sigma)
{
  return sigma * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
}

void OdometryNoiseModel::push(const OdometrySample& truth, double now_s)
{
  OdometrySample noisy = truth;
  noisy.position_m += gaussian3(config_.position_noise_m);
  const Eigen::Vector3d velocity_noise = gaussian3(config_.velocity_noise_mps);
  noisy.angular_velocity_body_rad_s += gaussian3(config_.angular_velocity_noise_rad_s);
  const Eigen::Vector3d rotation_error =
      gaussian3(config_.orientation_noise_rad) +
      Eigen::Vector3d(config_.orientation_bias_roll_rad, config_.orientation_bias_pitch_rad, 0.0);
  if (rotation_error.norm() > 0.0)
  {
    const Eigen::Quaterniond error(
        Eigen::AngleAxisd(rotation_error.norm(), rotation_error.normalized()));
    noisy.orientation = (truth.orientation * error).normalized();
    // An estimator's velocity comes from its positions, not from its attitude: its map-frame
    // velocity does not turn with an attitude error, and it reports it in its own (wrong) body
    // frame, so that orientation * twist gives the map velocity back.
    noisy.linear_velocity_body_mps = error.conjugate() * truth.linear_velocity_body_mps;
  }
  noisy.linear_velocity_body_mps += velocity_noise;
  delay_.push(now_s, noisy);
}

std::vector<OdometrySample> OdometryNoiseModel::popReady(double now_s)
{
  return delay_.popReady(now_s);
}

std::string validate(const OdometryNoiseModel::Config& c)
{
  ConfigCheck check;
  check.nonNegative("position_noise_m", c.position_noise_m)
      .nonNegative("velocity_noise_mps", c.velocity_noise_mps)
      .nonNegative("orientation_noise_rad", c.orientation_noise_rad)
      .nonNegative("angular_velocity_noise_rad_s", c.angular_velocity_noise_rad_s)
      .require(std::abs(c.orientation_bias_roll_rad) <= 0.2,
               "orientation_bias_roll_rad must be within +-0.2 rad")
      .require(std::abs(c.orientation_bias_pitch_rad) <= 0.2,
               "orientation_bias_pitch_rad must be within +-0.2 rad")
      .nonNegative("latency_s", c.latency_s);
  return check.error();
}

}  // namespace sim
}  // namespace surface_teleop
