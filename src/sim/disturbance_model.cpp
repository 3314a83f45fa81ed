#include "surface_teleop/sim/disturbance_model.h"

#include "config_check.h"

#include <cmath>

namespace surface_teleop
{
namespace sim
{
DisturbanceModel::DisturbanceModel(const Config& config)
  : config_(config),
    rng_(config.seed),
    gust_elapsed_s_(config.gust_duration_s),
    mean_wind_mps_(config.mean_wind_mps * std::cos(config.mean_wind_direction_rad),
                   config.mean_wind_mps * std::sin(config.mean_wind_direction_rad), 0.0)
{
  // Start the turbulence in its stationary distribution rather than at rest.
  turbulence_mps_ = Eigen::Vector3d(config_.turbulence_xy_mps * normal_(rng_),
                                    config_.turbulence_xy_mps * normal_(rng_),
                                    config_.turbulence_z_mps * normal_(rng_));
}

void DisturbanceModel::step(double dt_s)
{
  // First-order Gauss-Markov: w_k+1 = a w_k + sigma sqrt(1 - a^2) n_k, a = exp(-dt / tau),
  // whose stationary standard deviation is sigma at any dt.
  const double a = std::exp(-dt_s / config_.turbulence_correlation_time_s);
  const double b = std::sqrt(1.0 - a * a);
  turbulence_mps_.x() = a * turbulence_mps_.x() + b * config_.turbulence_xy_mps * normal_(rng_);
  turbulence_mps_.y() = a * turbulence_mps_.y() + b * config_.turbulence_xy_mps * normal_(rng_);
  turbulence_mps_.z() = a * turbulence_mps_.z() + b * config_.turbulence_z_mps * normal_(rng_);

  if (!gustActive() && uniform_(rng_) < config_.gust_rate_per_s * dt_s)
  {
    const double heading = 2.0 * M_PI * uniform_(rng_);
    gust_direction_ = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
    gust_amplitude_mps_ = config_.gust_min_peak_mps +
                          (config_.gust_peak_mps - config_.gust_min_peak_mps) * uniform_(rng_);
    gust_elapsed_s_ = 0.0;
  }
  if (gustActive())
  {
    gust_elapsed_s_ += dt_s;
    const double phase = std::min(gust_elapsed_s_ / config_.gust_duration_s, 1.0);
    gust_mps_ = 0.5 * gust_amplitude_mps_ * (1.0 - std::cos(2.0 * M_PI * phase)) * gust_direction_;
  }
  else
  {
    gust_mps_.setZero();
  }
}

std::string validate(const DisturbanceModel::Config& c)
{
  ConfigCheck check;
  check.nonNegative("mean_wind_mps", c.mean_wind_mps)
      .finite("mean_wind_direction_rad", c.mean_wind_direction_rad)
      .nonNegative("turbulence_xy_mps", c.turbulence_xy_mps)
      .nonNegative("turbulence_z_mps", c.turbulence_z_mps)
      .positive("turbulence_correlation_time_s", c.turbulence_correlation_time_s)
      .nonNegative("gust_rate_per_s", c.gust_rate_per_s)
      .nonNegative("gust_min_peak_mps", c.gust_min_peak_mps)
      .nonNegative("gust_peak_mps", c.gust_peak_mps)
      .require(c.gust_peak_mps >= c.gust_min_peak_mps, "gust_peak_mps must be >= gust_min_peak_mps")
      .positive("gust_duration_s", c.gust_duration_s)
      .finite("constant_force_x_n", c.constant_force_x_n)
      .finite("constant_force_y_n", c.constant_force_y_n)
      .finite("constant_force_z_n", c.constant_force_z_n);
  return check.error();
}

}  // namespace sim
}  // namespace surface_teleop
