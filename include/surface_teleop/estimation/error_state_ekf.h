// Error-state extended Kalman filter of the MAV (paper Section III: position and velocity in the
// map frame from the IMU and the stereo odometry), after J. Sola, "Quaternion kinematics for the
// error-state Kalman filter" (2017), sections 5 and 6, with the attitude error in the local
// (body) frame: q_true = q * Exp(dtheta).
//
// Nominal state: position p and velocity v of base_link in map (ENU), orientation q (base_link
// FLU -> map), accelerometer bias b_a and gyro bias b_g (body), barometer bias b_h (m), and the
// VO's position drift d (m, map): the VO reports p + d. Odometry drifts: its error is not white
// but a random walk of its frame (as ethzasl_msf's vision-frame states model it); with d in the
// state, a measurement of where the MAV is relative to the structure or the floor corrects p,
// and the VO's disagreement with it goes into d instead of fighting the VO pose by pose.
// Error state (19): [dp dv dtheta db_a db_g db_h dd], indices in ErrorIndex.
// Plain functions of a FilterState value: thread-safe, no allocation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace surface_teleop
{
namespace estimation
{
constexpr int kErrorDim = 19;
namespace ErrorIndex
{
constexpr int kPosition = 0;
constexpr int kVelocity = 3;
constexpr int kAttitude = 6;
constexpr int kAccelBias = 9;
constexpr int kGyroBias = 12;
constexpr int kBaroBias = 15;
constexpr int kVoDrift = 16;
}  // namespace ErrorIndex

using ErrorCovariance = Eigen::Matrix<double, kErrorDim, kErrorDim>;
using ErrorVector = Eigen::Matrix<double, kErrorDim, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct FilterState
{
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();             // p: base_link in map
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();           // v: in map
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // q: base_link -> map
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();        // b_a: body
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();        // b_g: body
  double baro_bias_m = 0.0;                                         // b_h
  Eigen::Vector3d vo_drift_m = Eigen::Vector3d::Zero();             // d: VO position - p
  ErrorCovariance covariance = ErrorCovariance::Identity();         // of the error state
};

// A measurement linearised at the nominal state: residual = z - h(x) ~ H dx + noise.
template <int N>
struct LinearizedMeasurement
{
  Eigen::Matrix<double, N, 1> residual;
  Eigen::Matrix<double, N, kErrorDim> jacobian;
  Eigen::Matrix<double, N, N> noise_covariance;
};

struct UpdateOutcome
{
  bool accepted = false;
  double mahalanobis_squared = 0.0;  // r^T S^-1 r, the normalised innovation squared
};

class ErrorStateEkf
{
public:
  struct Config
  {
    double gravity_mps2 = 9.81;  // along -z of map
    // IMU noise model (IEEE Std 952 densities, as config/m100_sim.yaml's imu block).
    double gyro_noise_density_rad_s_sqrt_hz = 0.0003394;
    double gyro_random_walk_rad_s2_sqrt_hz = 3.8785e-5;
    double accel_noise_density_mps2_sqrt_hz = 0.004;
    double accel_random_walk_mps3_sqrt_hz = 0.006;
    // Barometer bias: first-order Gauss-Markov with this stationary sigma and time constant.
    double baro_bias_sigma_m = 0.15;
    double baro_bias_correlation_time_s = 60.0;
    // VO drift d: a random walk of this density (0: the VO's pose is taken as absolute, d
    // stays at zero).
    double vo_drift_random_walk_m_sqrt_s = 0.01;
  };

  explicit ErrorStateEkf(const Config& config) : config_(config) {}

  // Integrates the bias-corrected IMU sample over dt_s (Sola eq. 260 nominal kinematics with a
  // mid-interval attitude; eq. 269 error transition and noise), then P = F P F^T + Q.
  // grow_vo_drift false: the drift's random walk is not added (no reference observes it).
  void propagate(const Eigen::Vector3d& angular_velocity_rad_s,
                 const Eigen::Vector3d& specific_force_mps2, double dt_s, FilterState* state,
                 bool grow_vo_drift = true) const;

  // Kalman update with a chi-square gate (gate_threshold <= 0: no gate); on acceptance injects
  // the error into the nominal state and resets it (Sola eq. 282-287).
  template <int N>
  UpdateOutcome update(const LinearizedMeasurement<N>& measurement, double gate_threshold,
                       FilterState* state) const;

  const Config& config() const
  {
    return config_;
  }

private:
  Config config_;
};

std::string validate(const ErrorStateEkf::Config& config);

// Measurement models, linearised at `state`. ----------------------------------------------

// The VO's pose of base_link in map: position p + d. covariance_xyz_rxyz: 6x6 in the order
// x y z rotx roty rotz, the rotation part about the axes of map (the pose's parent frame), as
// nav_msgs/Odometry.
LinearizedMeasurement<6> poseMeasurement(const FilterState& state,
                                         const Eigen::Vector3d& position_m,
                                         const Eigen::Quaterniond& orientation,
                                         const Matrix6d& covariance_xyz_rxyz);
// The same without the position's z (rows x, y and the three rotations).
LinearizedMeasurement<5> withoutHeight(const LinearizedMeasurement<6>& pose);

// Position fix along N unit directions (columns of `directions`, map): observed_m(k) is the
// position's component along direction k, with standard deviation std_m(k) (the directions are
// independent: an eigenbasis of the fix's covariance).
template <int N>
LinearizedMeasurement<N> positionFixMeasurement(const FilterState& state,
                                                const Eigen::Matrix<double, 3, N>& directions,
                                                const Eigen::Matrix<double, N, 1>& observed_m,
                                                const Eigen::Matrix<double, N, 1>& std_m);

// Forgets the VO drift (d = 0, uncorrelated, its variance 0): the VO re-anchors on p.
void resetVoDrift(FilterState* state);

// Downward laser: range along body -z to a horizontal floor at floor_z_m, with
// z - floor_z = range cos(roll) cos(pitch) + offset_m.
LinearizedMeasurement<1> laserRangeMeasurement(const FilterState& state, double range_m,
                                               double floor_z_m, double offset_m, double noise_m);

// Barometric height above take-off: h = (z - takeoff_z) + b_h.
LinearizedMeasurement<1> baroHeightMeasurement(const FilterState& state, double height_m,
                                               double takeoff_z_m, double noise_m);

// Zero velocity (the vehicle stands on the ground).
LinearizedMeasurement<3> zeroVelocityMeasurement(const FilterState& state, double std_mps);

// Roll and pitch of an external attitude (the autopilot's): the direction of map's z axis in
// body, its horizontal components; the yaw of `orientation` is not used.
LinearizedMeasurement<2> tiltMeasurement(const FilterState& state,
                                         const Eigen::Quaterniond& orientation, double std_rad);

// Sets the pose to a measured VO one with its covariance (local attitude error), the VO drift to
// zero, and drops the correlations of position, attitude and drift with the rest of the state.
void resetPose(const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation,
               const Matrix6d& covariance_xyz_rxyz, FilterState* state);

// Sets the velocity to zero with standard deviation velocity_std_mps and the accelerometer
// bias's uncertainty back to accel_bias_std_mps2 (its value kept), and drops their
// correlations with the rest of the state: the filter was sure of a velocity that was wrong.
void resetVelocity(double velocity_std_mps, double accel_bias_std_mps2, FilterState* state);

// Rotation-vector maps of SO(3) (Sola eq. 101 and 105).
Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& rotation_vector);
Eigen::Vector3d quaternionLog(const Eigen::Quaterniond& q);

}  // namespace estimation
}  // namespace surface_teleop
