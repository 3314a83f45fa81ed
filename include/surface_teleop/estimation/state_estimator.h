// The MAV's state estimator (paper Section III): the error-state EKF of error_state_ekf.h fed
// with the IMU (propagation at its rate), the stereo VO pose, the downward laser, the
// barometer, zero velocity on the ground and optionally the autopilot's roll and pitch.
//
// Delayed measurements: the filter keeps a timeline of the last buffer_duration_s: every IMU
// sample and every fused measurement with the filter state just after it. A measurement
// stamped in the past is fused at its stamp (the state there is restored and propagated to the
// stamp with the interpolated IMU), then the later events are re-run: IMU propagation and the
// measurements accepted before, in time order. A measurement older than the buffer is refused
// and counted; one newer than the last IMU sample waits until the IMU reaches its stamp.
//
// Outliers: every update passes a chi-square gate on its innovation. A run of
// vo_reset_after_rejections consecutive rejected VO poses while the VO reports OK means one of
// the two went wrong. The VO is the likelier: the IMU and the height sensors disagree with it
// (a climb taken for a pitch by a VO that sees only far points, a stereo mismatch), so with
// vo_request_reanchor the filter first keeps its own pose and asks the VO to re-anchor on it
// (counted; the node publishes the request). Only when a second run follows, the VO not having
// re-anchored (or it re-anchored far away, or the filter drifted while dead reckoning), is the
// pose reset to the VO's, and counted. Each reset also multiplies the VO noise by
// vo_reset_covariance_scale; the
// inflation decays by vo_noise_inflation_decay per accepted pose that fits (its normalised
// innovation below its 6 degrees of freedom). A VO that keeps disagreeing with the other
// sensors (a constant height offset against the laser) is then fused with the weight it
// deserves instead of being reset over and over.
// With vo_fuse_without_height, a VO pose refused by the gate while a height sensor (laser or
// barometer) was accepted within vo_height_sensor_window_s is tried again without its height
// (x, y and the attitude, its own gate): a VO that misjudges a climb (far landmarks, the
// ambiguous stripes of a mezzanine's edge) still holds the horizontal position, which the IMU
// alone would lose within a second. Counted (vo_fused_without_height).
//
// Times are seconds on the sensors' clock (any origin). Not thread-safe.
#pragma once

#include "surface_teleop/estimation/error_state_ekf.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace estimation
{
struct ImuSample
{
  double t_s = 0.0;
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // body FLU
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();     // body FLU
};

struct PoseMeasurement
{
  double t_s = 0.0;                                                 // the image time
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();             // base_link in map
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // base_link -> map
  Matrix6d covariance = Matrix6d::Zero();  // x y z rotx roty rotz, rotation about map's axes
};

enum class Health
{
  kOk = 0,        // fused with the VO
  kDegraded = 1,  // dead reckoning on the IMU and the heights
  kLost = 2       // no usable VO for longer than lost_timeout_s
};
const char* healthName(Health health);

enum class UpdateStatus
{
  kAccepted,
  kRejectedGate,      // chi-square outlier
  kRejectedTooOld,    // older than the buffer
  kIgnored,           // not a measurement (out of range, not initialised, switched off)
  kPending,           // newer than the last IMU sample: fused when the IMU reaches it
  kReset,             // VO pose taken after a run of rejections
  kReanchorRequested  // rejected, after a run of rejections: the VO should re-anchor
};

struct MeasurementCounters
{
  std::uint32_t accepted = 0;
  std::uint32_t rejected_gate = 0;
  std::uint32_t rejected_too_old = 0;
  std::uint32_t rejected() const
  {
    return rejected_gate + rejected_too_old;
  }
};

// A position measured against a mapped structure (structure_tracker.h): where base_link is, with
// a covariance that is large along the directions the structure does not observe (along a
// facade, up a pillar).
struct PositionFix
{
  double t_s = 0.0;  // the cloud's time
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

struct EstimatorCounters
{
  MeasurementCounters vo;
  MeasurementCounters position_fix;
  MeasurementCounters laser;
  MeasurementCounters baro;
  MeasurementCounters zero_velocity;
  MeasurementCounters attitude;
  std::uint32_t vo_resets = 0;
  std::uint32_t vo_reanchor_requests = 0;
  std::uint32_t vo_fused_without_height = 0;  // of vo.accepted: refused whole, fused without z
  std::uint32_t zero_velocity_resets = 0;     // zero_velocity_reset_after_rejections reached
  std::uint32_t imu_samples = 0;
  std::uint32_t imu_out_of_order = 0;  // not later than the previous sample: dropped
};

class StateEstimator
{
public:
  struct Config
  {
    ErrorStateEkf::Config ekf;

    // Initial uncertainty at the take-off pose; the biases start at zero with the IMU's
    // turn-on sigmas, the barometer bias with ekf.baro_bias_sigma_m.
    double initial_position_std_m = 0.02;
    double initial_velocity_std_mps = 0.05;
    double initial_tilt_std_rad = 0.02;
    double initial_yaw_std_rad = 0.02;
    double initial_accel_bias_std_mps2 = 0.196;
    double initial_gyro_bias_std_rad_s = 0.0087;
    // > 0: roll and pitch from the mean specific force of this many first IMU samples (the
    // vehicle must stand still); 0: level, as given.
    int leveling_samples = 0;

    double buffer_duration_s = 1.0;  // how late a measurement may be

    // VO pose: R = max(vo_covariance_scale * C_vo, floor^2) on the diagonal.
    double vo_covariance_scale = 1.0;
    double vo_position_std_floor_m = 0.005;
    double vo_rotation_std_floor_rad = 0.002;
    double vo_gate_probability = 0.9999;
    int vo_reset_after_rejections = 10;      // 0: never reset
    bool vo_request_reanchor = true;         // ask the VO to re-anchor before a reset
    bool vo_fuse_without_height = true;      // a refused pose tried again without its z
    double vo_height_sensor_window_s = 0.5;  // ... when a height update was accepted this recently
    double vo_reset_covariance_scale = 4.0;  // VO noise inflation per reset
    double vo_noise_inflation_decay = 0.95;  // per accepted VO pose that fits
    double vo_max_noise_inflation = 1000.0;
    double vo_timeout_s = 0.3;    // OK while a VO update was accepted this recently
    double lost_timeout_s = 3.0;  // LOST after this long without one
    // A VO that keeps losing its track and coming back (bland paint: a few dozen corners, each
    // re-start from the estimate, whose poses chain small errors into metres) is not a
    // localization: vo_flicker_max_losses LOST episodes within vo_flicker_window_s make the
    // health DEGRADED (the controller holds), and LOST (it lands) when that lasts
    // lost_timeout_s. 0: off.
    int vo_flicker_max_losses = 5;
    double vo_flicker_window_s = 5.0;
    // LOST when the last IMU sample is older: no estimate at all. Above the simulator's 0.1 s
    // catch-up bursts (and a loaded computer's scheduling): a late sample is not a lost IMU.
    double imu_timeout_s = 0.5;

    // Laser: z - floor_z = range cos(roll) cos(pitch) + laser_offset_m, within its range.
    bool use_laser = true;
    double laser_noise_m = 0.01;
    double laser_min_range_m = 0.05;  // at or below: no return (sensor_msgs/Range min_range)
    double laser_max_range_m = 4.0;
    // The M100's telemeter sits at the skids' level, which stand 0.148 m below base_link
    // (urdf/m100.urdf): it reads 0 on the ground.
    double laser_offset_m = 0.148;
    double laser_max_tilt_rad = 0.7;  // beyond it the beam leaves the floor under the MAV
    double laser_gate_probability = 0.999;
    double floor_z_m = 0.0;

    // Barometer: h = (z - takeoff_z) + bias.
    bool use_baro = true;
    double baro_noise_m = 0.05;
    double baro_gate_probability = 0.999;
    double takeoff_z_m = 0.0;

    // Zero velocity while the vehicle is on the ground, every zero_velocity_period_s.
    bool use_zero_velocity = true;
    double zero_velocity_std_mps = 0.02;
    double zero_velocity_period_s = 0.1;
    double zero_velocity_gate_probability = 0.999;
    // On the ground the autopilot's status is a fact: a run of this many zero-velocity updates
    // refused by the gate means the estimate is running away (a velocity it is sure of and
    // wrong, after a landing on dead reckoning), and the velocity is reset to zero with
    // zero_velocity_std_mps and the accelerometer bias's uncertainty to its initial one. 0: never.
    int zero_velocity_reset_after_rejections = 5;

    // The autopilot's roll and pitch, off by default: its filter is not independent of our
    // IMU and the VO observes the attitude far better.
    bool use_attitude = false;
    double attitude_tilt_std_rad = 0.05;
    double attitude_gate_probability = 0.999;

    // Position fixes against the structure: the directions of the fix's covariance with a
    // standard deviation up to position_fix_max_std_m are fused (the others say nothing), each
    // with at least position_fix_std_floor_m.
    bool use_position_fix = true;
    double position_fix_max_std_m = 0.3;
    double position_fix_std_floor_m = 0.01;
    double position_fix_gate_probability = 0.999;
    // The VO's drift (ekf.vo_drift_random_walk_m_sqrt_s) grows only while position fixes are
    // accepted, and for this long after the last one: without a reference that observes it, a
    // growing drift only loosens the VO's hold on the position (measured: with it growing all
    // along, vo_dropout.test's 3 s hold on dead reckoning left the surface by 34 cm, bound 20
    // cm; it stays within it when the drift is frozen). The first fix after a longer gap
    // first adds the drift's variance of the gap (at most 300 s of it).
    double position_fix_timeout_s = 2.0;
  };

  explicit StateEstimator(const Config& config);

  // Starts (again) at the given pose at rest; the first IMU sample after this sets the time.
  void initialize(const Eigen::Vector3d& position_m, double yaw_rad);
  bool initialized() const
  {
    return started_;
  }

  // Propagates to the sample's time; false when dropped (not initialised, not newer).
  bool addImu(const ImuSample& sample);

  UpdateStatus addVoPose(const PoseMeasurement& pose);
  UpdateStatus addLaserRange(double t_s, double range_m);
  UpdateStatus addBaroHeight(double t_s, double height_above_takeoff_m);
  UpdateStatus addAttitude(double t_s, const Eigen::Quaterniond& orientation);
  UpdateStatus addPositionFix(const PositionFix& fix);
  // From the flight status: zero-velocity updates while on the ground.
  void setOnGround(bool on_ground);
  // The VO's own state. A LOST report does not degrade the health by itself (a frame or two
  // are bridged by the IMU; vo_timeout_s without a pose does): it stops the VO's disagreeing
  // poses from counting towards a reset until a pose or an OK report stamped after it.
  void reportVoState(double t_s, bool lost);

  // The state at the last IMU sample.
  const FilterState& state() const;
  double time_s() const;
  Eigen::Vector3d angularVelocity() const;  // last gyro sample minus its bias, body

  // At now_s (normally the last IMU sample's time, later when the IMU has stopped).
  Health health(double now_s) const;
  std::string healthReason(double now_s) const;  // empty when OK
  // Time since the stamp of the last accepted VO pose (since the start when none).
  double voAge(double now_s) const;
  const EstimatorCounters& counters() const
  {
    return counters_;
  }
  // The factor on the VO noise (1 unless resets have inflated it).
  double voNoiseInflation() const
  {
    return vo_noise_inflation_;
  }
  const Config& config() const
  {
    return config_;
  }

private:
  enum class Kind
  {
    kImu,
    kVoPose,
    kVoReset,
    kLaser,
    kBaro,
    kZeroVelocity,
    kAttitude,
    kPositionFix,
    kVoDriftReset,  // the VO was asked to re-anchor on the estimate: its drift starts again at 0
    kZeroVelocityReset  // on the ground, zero velocity refused in a row: the velocity is reset
  };
  struct Event
  {
    Kind kind = Kind::kImu;
    double t_s = 0.0;
    ImuSample imu;             // kImu
    PoseMeasurement pose;      // kVoPose, kVoReset
    double noise_scale = 1.0;  // kVoPose, kVoReset: the VO noise inflation when first fused
    double value = 0.0;        // kLaser: range; kBaro: height
    Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // kAttitude
    // kPositionFix: the fused directions (columns) of the fix, its position along each and the
    // standard deviation there.
    int fix_directions = 0;
    Eigen::Matrix3d fix_basis = Eigen::Matrix3d::Identity();
    Eigen::Vector3d fix_observed_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d fix_std_m = Eigen::Vector3d::Zero();
    double drift_catch_up_m2 = 0.0;  // kPositionFix: drift variance of the gap before it
    bool without_height = false;     // kVoPose: fused without its z (vo_fuse_without_height)
    bool reset_drift_after = false;  // kVoPose without height: the VO was asked to re-anchor
    bool accepted = false;
    FilterState state;  // just after the event
  };

  UpdateStatus insert(Event event);
  UpdateStatus fuseNew(Event* event, FilterState* state);
  UpdateOutcome applyMeasurement(const Event& event, bool gated, FilterState* state) const;
  void propagateTo(std::size_t previous_index, double t_s, FilterState* state) const;
  void processPending();
  void prune();
  MeasurementCounters& countersOf(Kind kind);
  Matrix6d voNoise(const Matrix6d& covariance) const;
  // The VO's LOST episodes that started within vo_flicker_window_s before now_s.
  int voLossesInWindow(double now_s) const;
  // How long the VO has been flickering (vo_flicker_max_losses reached), -1 when it is not.
  double voFlickerDuration(double now_s) const;

  Config config_;
  ErrorStateEkf ekf_;
  // Gates: chi-square quantiles of the configured probabilities.
  double vo_gate_ = 0.0;
  double vo_without_height_gate_ = 0.0;  // 5 degrees of freedom
  double laser_gate_ = 0.0;
  double baro_gate_ = 0.0;
  double zero_velocity_gate_ = 0.0;
  double attitude_gate_ = 0.0;
  double position_fix_gates_[3] = {0.0, 0.0, 0.0};  // for 1, 2, 3 fused directions

  FilterState initial_state_;
  double initial_yaw_rad_ = 0.0;
  bool started_ = false;
  std::deque<Event> events_;    // time-ordered; the front one is always an IMU sample
  std::vector<Event> pending_;  // newer than the last IMU sample, time-ordered
  Eigen::Vector3d leveling_sum_ = Eigen::Vector3d::Zero();
  int leveling_count_ = 0;

  bool on_ground_ = false;
  double last_zero_velocity_t_s_ = -1e300;
  double start_t_s_ = 0.0;
  double last_vo_accepted_t_s_ = -1e300;
  double last_fix_accepted_t_s_ = -1e300;
  double last_height_accepted_t_s_ = -1e300;  // laser or barometer
  bool vo_reported_lost_ = false;
  std::deque<double> vo_loss_starts_s_;  // stamps of the VO's LOST episodes, the window's
  double vo_flicker_since_s_ = 0.0;      // the loss that made the window reach the maximum
  double vo_lost_t_s_ = 0.0;
  int consecutive_vo_rejections_ = 0;
  int consecutive_vo_height_refusals_ = 0;  // VO poses in a row fused without their z
  int consecutive_zero_velocity_refusals_ = 0;
  bool vo_reanchor_pending_ = false;  // asked the VO to re-anchor, no VO pose accepted since
  double vo_noise_inflation_ = 1.0;
  EstimatorCounters counters_;
};

std::string validate(const StateEstimator::Config& config);

}  // namespace estimation
}  // namespace surface_teleop
