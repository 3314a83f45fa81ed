// A synthetic manoeuvring flight with exact kinematics and the sensor streams the estimator
// sees on the M100 (IMU, delayed VO, laser, barometer), for the estimator's tests and
// benchmark. The IMU, laser and barometer errors are the simulator's models (sim::ImuModel,
// sim::LaserRangefinder, sim::Barometer). Deterministic for a given seed. Not thread-safe.
#pragma once

#include "surface_teleop/estimation/state_estimator.h"
#include "surface_teleop/sim/height_sensors.h"
#include "surface_teleop/sim/imu_model.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <vector>

namespace surface_teleop
{
namespace estimation
{
struct TruthSample
{
  double t_s = 0.0;
  Eigen::Vector3d position_m;
  Eigen::Vector3d velocity_mps;
  Eigen::Quaterniond orientation;          // base_link -> map
  Eigen::Vector3d angular_velocity_rad_s;  // body
  Eigen::Vector3d specific_force_mps2;     // body
};

// Hover, then circles of 1.5 m at 0.75 m/s with height oscillations, a burst of 2 m/s^2
// accelerations, a full yaw turn at up to 2 rad/s, and hover again; attitude as a quadrotor's
// (thrust along body z).
class SyntheticFlight
{
public:
  struct Config
  {
    double duration_s = 70.0;
    Eigen::Vector3d start_m = Eigen::Vector3d(0.0, 0.0, 1.2);
    double start_yaw_rad = 0.3;
    double gravity_mps2 = 9.81;
    bool manoeuvres = true;  // false: stands still at start_m the whole time
  };

  explicit SyntheticFlight(const Config& config) : config_(config) {}
  TruthSample at(double t_s) const;
  const Config& config() const
  {
    return config_;
  }

private:
  Eigen::Vector3d position(double t_s) const;
  Eigen::Matrix3d rotation(double t_s) const;
  double yaw(double t_s) const;
  Config config_;
};

struct SensorEvent
{
  enum class Type
  {
    kImu,
    kVo,
    kLaser,
    kBaro
  };
  Type type = Type::kImu;
  double arrival_s = 0.0;  // when the estimator receives it
  double stamp_s = 0.0;    // what it measures
  ImuSample imu;
  PoseMeasurement vo;
  double value = 0.0;  // laser range or barometric height
  // Truth at stamp_s, for the checks.
  Eigen::Vector3d true_accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d true_gyro_bias_rad_s = Eigen::Vector3d::Zero();
  double true_baro_bias_m = 0.0;
};

struct SensorSimulationConfig
{
  sim::ImuModel::Config imu;
  double imu_rate_hz = 100.0;
  double vo_rate_hz = 20.0;
  double vo_time_offset_s = 0.0037;  // image times off the IMU grid
  double vo_min_delay_s = 0.03;
  double vo_max_delay_s = 0.10;
  double vo_position_noise_m = 0.015;
  double vo_rotation_noise_rad = 0.5 * 3.14159265358979 / 180.0;
  sim::LaserRangefinder::Config laser;
  double laser_rate_hz = 50.0;
  double floor_z_m = 0.0;
  double laser_offset_m = 0.148;  // the telemeter below base_link, as the estimator's default
  sim::Barometer::Config baro;
  double baro_rate_hz = 50.0;
  double takeoff_z_m = 0.0;
  std::uint64_t seed = 7;
};

// Every sensor message of the flight, in arrival order (VO arrives in stamp order).
std::vector<SensorEvent> simulateSensors(const SyntheticFlight& flight,
                                         const SensorSimulationConfig& config);

struct FlightErrors
{
  double position_rms_m = 0.0;  // over the IMU samples after the warm-up
  double velocity_rms_mps = 0.0;
  double max_position_error_m = 0.0;
  double vo_position_rms_m = 0.0;  // the VO's own error, the baseline to improve on
  int samples = 0;
};

// Feeds the events to the estimator (initialised at the flight's start pose unless it already
// is) and compares its state with the truth after every IMU sample later than warm_up_s.
// after_imu, when set, runs after each IMU sample (e.g. to check the health).
FlightErrors runFlight(
    const SyntheticFlight& flight, const std::vector<SensorEvent>& events,
    StateEstimator* estimator, double warm_up_s,
    const std::function<void(const SensorEvent&, const TruthSample&)>& after_imu = nullptr);

}  // namespace estimation
}  // namespace surface_teleop
