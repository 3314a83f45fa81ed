#include "surface_teleop/sim/height_sensors.h"

#include "config_check.h"

#include <cmath>
#include <limits>

namespace surface_teleop
{
namespace sim
{
Barometer::Barometer(const Config& config) : config_(config), rng_(config.seed) {}

double Barometer::measure(double true_height_m, double dt_s)
{
  // Gauss-Markov drift, stationary standard deviation drift_sigma_m.
  const double a = std::exp(-dt_s / config_.drift_correlation_time_s);
  drift_m_ = a * drift_m_ + std::sqrt(1.0 - a * a) * config_.drift_sigma_m * normal_(rng_);
  return true_height_m + drift_m_ + config_.noise_m * normal_(rng_);
}

LaserRangefinder::LaserRangefinder(const Config& config) : config_(config), rng_(config.seed) {}

double LaserRangefinder::measure(double height_above_floor_m, double roll_rad, double pitch_rad)
{
  // The beam along body -z meets a horizontal floor after h / (cos(roll) cos(pitch)).
  const double tilt_cosine = std::cos(roll_rad) * std::cos(pitch_rad);
  if (tilt_cosine <= 0.0)
    return std::numeric_limits<double>::infinity();
  const double range = height_above_floor_m / tilt_cosine + config_.noise_m * normal_(rng_);
  if (range > config_.max_range_m)
    return std::numeric_limits<double>::infinity();
  // Nearer than the sensor can measure (on its skids the M100's sensor sits at the floor):
  // REP 117's "too close", never a reading. A clamp to min_range_m would be a false height,
  // and published as float32 it lands just above an estimator's double min_range.
  if (range < config_.min_range_m)
    return -std::numeric_limits<double>::infinity();
  return range;
}

std::string validate(const Barometer::Config& c)
{
  ConfigCheck check;
  check.nonNegative("noise_m", c.noise_m)
      .nonNegative("drift_sigma_m", c.drift_sigma_m)
      .positive("drift_correlation_time_s", c.drift_correlation_time_s);
  return check.error();
}

std::string validate(const LaserRangefinder::Config& c)
{
  ConfigCheck check;
  check.nonNegative("min_range_m", c.min_range_m)
      .positive("max_range_m", c.max_range_m)
      .require(c.max_range_m > c.min_range_m, "max_range_m must exceed min_range_m")
      .nonNegative("noise_m", c.noise_m)
      .positive("field_of_view_rad", c.field_of_view_rad);
  return check.error();
}

}  // namespace sim
}  // namespace surface_teleop
