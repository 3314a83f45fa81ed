#include "surface_teleop/estimation/synthetic_flight.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace surface_teleop
{
namespace estimation
{
namespace
{
constexpr double kPi = 3.14159265358979323846;
// Step of the central differences: truncation ~1e-7, round-off ~1e-10 at these magnitudes.
constexpr double kDiffStep_s = 1e-3;

// 0 before a, 1 after b, C2-smooth (quintic) in between.
double smoothStep(double t, double a, double b)
{
  const double x = std::clamp((t - a) / (b - a), 0.0, 1.0);
  return x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
}
}  // namespace

Eigen::Vector3d SyntheticFlight::position(double t) const
{
  if (!config_.manoeuvres)
    return config_.start_m;
  const double d = config_.duration_s;
  // Manoeuvres between hovers at the start and at the end.
  const double envelope = smoothStep(t, 3.0, 9.0) * (1.0 - smoothStep(t, d - 10.0, d - 4.0));
  const double radius = 1.5;
  const double rate = 0.5;
  Eigen::Vector3d offset(radius * (std::cos(rate * t) - 1.0), radius * std::sin(rate * t),
                         0.4 * std::sin(0.7 * t));
  // Accelerations of 2 m/s^2 along x and y.
  const double burst = smoothStep(t, 28.0, 31.0) * (1.0 - smoothStep(t, 38.0, 41.0));
  offset += burst * Eigen::Vector3d(0.5 * std::sin(2.0 * t), 0.3 * std::sin(2.6 * t), 0.0);
  return config_.start_m + envelope * offset;
}

double SyntheticFlight::yaw(double t) const
{
  if (!config_.manoeuvres)
    return config_.start_yaw_rad;
  const double envelope = smoothStep(t, 3.0, 9.0);
  return config_.start_yaw_rad + envelope * 0.6 * std::sin(0.25 * t) +
         2.0 * kPi * smoothStep(t, 45.0, 51.0);
}

Eigen::Matrix3d SyntheticFlight::rotation(double t) const
{
  const double h = kDiffStep_s;
  const Eigen::Vector3d accel = (position(t + h) - 2.0 * position(t) + position(t - h)) / (h * h);
  const Eigen::Vector3d z_body =
      (accel + config_.gravity_mps2 * Eigen::Vector3d::UnitZ()).normalized();
  const double psi = yaw(t);
  const Eigen::Vector3d heading(std::cos(psi), std::sin(psi), 0.0);
  const Eigen::Vector3d y_body = z_body.cross(heading).normalized();
  Eigen::Matrix3d R;
  R << y_body.cross(z_body), y_body, z_body;
  return R;
}

TruthSample SyntheticFlight::at(double t) const
{
  const double h = kDiffStep_s;
  TruthSample s;
  s.t_s = t;
  s.position_m = position(t);
  s.velocity_mps = (position(t + h) - position(t - h)) / (2.0 * h);
  const Eigen::Vector3d accel = (position(t + h) - 2.0 * s.position_m + position(t - h)) / (h * h);
  const Eigen::Matrix3d R = rotation(t);
  s.orientation = Eigen::Quaterniond(R);
  // Body rates: central difference of the rotation seen from the body at t.
  const Eigen::Quaterniond q_next(R.transpose() * rotation(t + h));
  const Eigen::Quaterniond q_prev(R.transpose() * rotation(t - h));
  s.angular_velocity_rad_s = (quaternionLog(q_next) - quaternionLog(q_prev)) / (2.0 * h);
  s.specific_force_mps2 = R.transpose() * (accel + config_.gravity_mps2 * Eigen::Vector3d::UnitZ());
  return s;
}

std::vector<SensorEvent> simulateSensors(const SyntheticFlight& flight,
                                         const SensorSimulationConfig& config)
{
  std::vector<SensorEvent> events;
  const double duration_s = flight.config().duration_s;
  std::mt19937_64 rng(config.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> delay(config.vo_min_delay_s, config.vo_max_delay_s);

  sim::ImuModel::Config imu_config = config.imu;
  imu_config.seed = config.seed * 10 + 1;
  sim::ImuModel imu(imu_config);
  const double imu_dt_s = 1.0 / config.imu_rate_hz;
  for (long k = 1; k * imu_dt_s <= duration_s; ++k)
  {
    const TruthSample truth = flight.at(k * imu_dt_s);
    const sim::ImuModel::Sample sample =
        imu.measure(truth.angular_velocity_rad_s, truth.specific_force_mps2, imu_dt_s);
    SensorEvent e;
    e.type = SensorEvent::Type::kImu;
    e.stamp_s = e.arrival_s = truth.t_s;
    e.imu.t_s = truth.t_s;
    e.imu.angular_velocity_rad_s = sample.angular_velocity_rad_s;
    e.imu.specific_force_mps2 = sample.linear_acceleration_mps2;
    e.true_accel_bias_mps2 = imu.accelBias();
    e.true_gyro_bias_rad_s = imu.gyroBias();
    events.push_back(e);
  }

  double last_vo_arrival_s = 0.0;
  for (long k = 1; k / config.vo_rate_hz + config.vo_time_offset_s <= duration_s; ++k)
  {
    const TruthSample truth = flight.at(k / config.vo_rate_hz + config.vo_time_offset_s);
    SensorEvent e;
    e.type = SensorEvent::Type::kVo;
    e.stamp_s = truth.t_s;
    // The VO processes its frames in order: it never delivers them out of order.
    e.arrival_s = std::max(truth.t_s + delay(rng), last_vo_arrival_s);
    last_vo_arrival_s = e.arrival_s;
    e.vo.t_s = truth.t_s;
    const Eigen::Vector3d dp(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d dtheta(normal(rng), normal(rng), normal(rng));
    e.vo.position_m = truth.position_m + config.vo_position_noise_m * dp;
    e.vo.orientation = quaternionExp(config.vo_rotation_noise_rad * dtheta) * truth.orientation;
    e.vo.covariance.setZero();
    e.vo.covariance.diagonal() << Eigen::Vector3d::Constant(
        std::pow(config.vo_position_noise_m, 2)),
        Eigen::Vector3d::Constant(std::pow(config.vo_rotation_noise_rad, 2));
    events.push_back(e);
  }

  sim::LaserRangefinder::Config laser_config = config.laser;
  laser_config.seed = config.seed * 10 + 2;
  sim::LaserRangefinder laser(laser_config);
  for (long k = 1; k / config.laser_rate_hz <= duration_s; ++k)
  {
    const TruthSample truth = flight.at(k / config.laser_rate_hz);
    const Eigen::Matrix3d R = truth.orientation.toRotationMatrix();
    const double roll = std::atan2(R(2, 1), R(2, 2));
    const double pitch = std::asin(-std::clamp(R(2, 0), -1.0, 1.0));
    SensorEvent e;
    e.type = SensorEvent::Type::kLaser;
    e.stamp_s = e.arrival_s = truth.t_s;
    e.value =
        laser.measure(truth.position_m.z() - config.floor_z_m - config.laser_offset_m, roll, pitch);
    events.push_back(e);
  }

  // The same drift without the white noise tells the truth of the bias.
  sim::Barometer::Config baro_config = config.baro;
  baro_config.seed = config.seed * 10 + 3;
  sim::Barometer baro(baro_config);
  baro_config.noise_m = 0.0;
  sim::Barometer baro_drift(baro_config);
  const double baro_dt_s = 1.0 / config.baro_rate_hz;
  for (long k = 1; k * baro_dt_s <= duration_s; ++k)
  {
    const TruthSample truth = flight.at(k * baro_dt_s);
    const double height_m = truth.position_m.z() - config.takeoff_z_m;
    SensorEvent e;
    e.type = SensorEvent::Type::kBaro;
    e.stamp_s = e.arrival_s = truth.t_s;
    e.value = baro.measure(height_m, baro_dt_s);
    e.true_baro_bias_m = baro_drift.measure(height_m, baro_dt_s) - height_m;
    events.push_back(e);
  }

  std::stable_sort(events.begin(), events.end(),
                   [](const SensorEvent& a, const SensorEvent& b)
                   {
                     if (a.arrival_s != b.arrival_s)
                       return a.arrival_s < b.arrival_s;
                     return static_cast<int>(a.type) < static_cast<int>(b.type);
                   });
  return events;
}

FlightErrors runFlight(const SyntheticFlight& flight, const std::vector<SensorEvent>& events,
                       StateEstimator* estimator, double warm_up_s,
                       const std::function<void(const SensorEvent&, const TruthSample&)>& after_imu)
{
  if (!estimator->initialized())
  {
    const TruthSample start = flight.at(0.0);
    const Eigen::Matrix3d R = start.orientation.toRotationMatrix();
    estimator->initialize(start.position_m, std::atan2(R(1, 0), R(0, 0)));
  }
  FlightErrors errors;
  double position_sq = 0.0;
  double velocity_sq = 0.0;
  double vo_sq = 0.0;
  int vo_samples = 0;
  for (const SensorEvent& e : events)
  {
    switch (e.type)
    {
      case SensorEvent::Type::kImu:
      {
        estimator->addImu(e.imu);
        const TruthSample truth = flight.at(e.stamp_s);
        if (e.stamp_s > warm_up_s)
        {
          const FilterState& s = estimator->state();
          const double position_error = (s.position_m - truth.position_m).norm();
          position_sq += position_error * position_error;
          velocity_sq += (s.velocity_mps - truth.velocity_mps).squaredNorm();
          errors.max_position_error_m = std::max(errors.max_position_error_m, position_error);
          ++errors.samples;
        }
        if (after_imu)
          after_imu(e, truth);
        break;
      }
      case SensorEvent::Type::kVo:
        estimator->addVoPose(e.vo);
        if (e.stamp_s > warm_up_s)
        {
          vo_sq += (e.vo.position_m - flight.at(e.stamp_s).position_m).squaredNorm();
          ++vo_samples;
        }
        break;
      case SensorEvent::Type::kLaser:
        estimator->addLaserRange(e.stamp_s, e.value);
        break;
      case SensorEvent::Type::kBaro:
        estimator->addBaroHeight(e.stamp_s, e.value);
        break;
    }
  }
  if (errors.samples > 0)
  {
    errors.position_rms_m = std::sqrt(position_sq / errors.samples);
    errors.velocity_rms_mps = std::sqrt(velocity_sq / errors.samples);
  }
  if (vo_samples > 0)
    errors.vo_position_rms_m = std::sqrt(vo_sq / vo_samples);
  return errors;
}

}  // namespace estimation
}  // namespace surface_teleop
