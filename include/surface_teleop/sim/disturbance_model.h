// Disturbances acting on the simulated vehicle: a steady draft, coloured-noise turbulence,
// occasional gusts and a constant force offset (the paper's cylinder flight had a payload imbalance
// and an upward bias, Section IV). Each is on by default and switched off by zeroing its magnitude.
// Seeded, so runs repeat. Not thread-safe.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <string>

namespace surface_teleop
{
namespace sim
{
class DisturbanceModel
{
public:
  struct Config
  {
    // An indoor hall with its doors open: a steady draft through the hall, turbulence around
    // it and gusts up to 2 m/s when the outside wind gusts through the doors.
    double mean_wind_mps = 0.5;
    double mean_wind_direction_rad = 0.0;  // where the draft blows to (ENU, 0: along +x)
    // Turbulence: first-order Gauss-Markov wind per axis with this standard deviation (the
    // first-order Dryden form), about a third of the gusts' peak indoors.
    double turbulence_xy_mps = 0.4;
    double turbulence_z_mps = 0.15;
    double turbulence_correlation_time_s = 2.0;
    // Gusts: Poisson arrivals, each a 1-cosine speed profile along a random horizontal
    // direction (the discrete gust shape of MIL-F-8785C) with a peak drawn uniformly in
    // [gust_min_peak_mps, gust_peak_mps].
    double gust_rate_per_s = 1.0 / 20.0;
    double gust_min_peak_mps = 1.0;
    double gust_peak_mps = 2.0;
    double gust_duration_s = 2.5;
    // Constant force in map (N): the paper's cylinder flight carried a heavy extra camera (a
    // weight imbalance, Section IV); -1.5 N is 150 g that the controller's hover thrust, set
    // without it, does not know.
    double constant_force_x_n = 0.15;
    double constant_force_y_n = -0.10;
    double constant_force_z_n = -1.5;
    std::uint64_t seed = 2;
  };

  explicit DisturbanceModel(const Config& config);

  void step(double dt_s);

  // Air velocity in map (draft + turbulence + gust).
  Eigen::Vector3d windVelocity() const
  {
    return mean_wind_mps_ + turbulence_mps_ + gust_mps_;
  }
  Eigen::Vector3d force() const
  {
    return Eigen::Vector3d(config_.constant_force_x_n, config_.constant_force_y_n,
                           config_.constant_force_z_n);
  }
  bool gustActive() const
  {
    return gust_elapsed_s_ < config_.gust_duration_s;
  }

private:
  Config config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  Eigen::Vector3d turbulence_mps_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gust_mps_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gust_direction_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d mean_wind_mps_;
  double gust_amplitude_mps_ = 0.0;
  double gust_elapsed_s_;
};

std::string validate(const DisturbanceModel::Config& config);

}  // namespace sim
}  // namespace surface_teleop
