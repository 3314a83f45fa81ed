// Height sensors of the simulated M100: the barometric height above take-off the DJI autopilot
// reports, and a short-range downward laser telemeter (paper Section III uses one for
// take-off and landing). Seeded. Not thread-safe.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace surface_teleop
{
namespace sim
{
class Barometer
{
public:
  struct Config
  {
    double noise_m = 0.05;  // white noise per sample
    // Slow drift of the pressure reference: first-order Gauss-Markov.
    double drift_sigma_m = 0.15;
    double drift_correlation_time_s = 60.0;
    std::uint64_t seed = 4;
  };

  explicit Barometer(const Config& config);

  // Height above the take-off point as measured, dt_s after the previous call.
  double measure(double true_height_m, double dt_s);

private:
  Config config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double drift_m_ = 0.0;
};

class LaserRangefinder
{
public:
  struct Config
  {
    double min_range_m = 0.05;
    double max_range_m = 4.0;  // short range only
    double noise_m = 0.01;
    double field_of_view_rad = 0.05;
    std::uint64_t seed = 5;
  };

  explicit LaserRangefinder(const Config& config);

  // Range along the body -z axis to a horizontal floor height_above_floor_m below, for a
  // body tilted by (roll, pitch). +infinity when there is no return within max_range_m,
  // -infinity when nearer than min_range_m (REP 117).
  double measure(double height_above_floor_m, double roll_rad, double pitch_rad);

  const Config& config() const
  {
    return config_;
  }

private:
  Config config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

std::string validate(const Barometer::Config& config);
std::string validate(const LaserRangefinder::Config& config);

}  // namespace sim
}  // namespace surface_teleop
