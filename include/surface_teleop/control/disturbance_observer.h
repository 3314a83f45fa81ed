// Disturbance observer: estimates the acceleration that the vehicle gets beyond what it was
// commanded (wind, drag, payload imbalance, a hover thrust that is not exactly right) from the
// measured velocity, so that eq. (16) can cancel it. An extension of the paper's controller,
// whose purely proportional-derivative law leaves a steady error of d / K_p under a constant
// disturbance d (the upward bias of the paper's cylinder flight).
//
// Model: v' = a + d, where a is the commanded acceleration passed through the autopilot's
// first-order attitude response and d is a slowly varying disturbance; a second-order observer
// (poles at -bandwidth) tracks v and d.
//
// Attitude aiding (attitude_bandwidth_radps > 0, and the measured attitude given): the model's
// acceleration a is what the controller believes the autopilot gave; on a vehicle whose attitude
// response or latency differs from the model, v' - a carries that error too, and an observer
// faster than ~2 rad/s feeds it back into the loop (limit cycles on the slow vehicles of the
// robustness bench). The acceleration of the measured attitude, a_m (the model's thrust along the
// measured thrust axis), does not depend on the model's timing: a second observer on (v, a_m) at
// attitude_bandwidth_radps follows a gust within a few tenths of a second. Its own error (an
// attitude bias, the thrust's scale) is slow, so the estimate is complemented at low frequency:
//   d = Q_fast (v' - a_m) + Q_slow (a_m - a),
// Q the observers' second-order low passes. At steady state this is v' - a, the model-based
// observer's integral action (no steady error even with a biased attitude); above
// bandwidth_radps it is the measured-attitude observer's. Horizontal axes only: the vertical one
// answers through the thrust within tens of ms and has no attitude to measure. Not thread-safe: one
// instance per control loop.
#pragma once

#include <Eigen/Core>

#include <string>

namespace surface_teleop
{
namespace control
{
struct DisturbanceObserverConfig
{
  bool enabled = true;
  double bandwidth_radps = 2.0;           // how fast the estimate follows a change of d
  double max_estimate_mps2 = 2.5;         // the estimate is clamped to this per axis
  double actuator_time_constant_s = 0.2;  // the autopilot's attitude response (M100: ~0.2 s)
  // The measured-attitude observer's bandwidth (0: no attitude aiding, the model-based observer
  // alone). Must exceed bandwidth_radps.
  double attitude_bandwidth_radps = 15.0;
};

std::string validate(const DisturbanceObserverConfig& config);

class DisturbanceObserver
{
public:
  explicit DisturbanceObserver(
      const DisturbanceObserverConfig& config = DisturbanceObserverConfig());

  // Restarts from the measured velocity with no disturbance (on the ground, or in a task).
  void reset(const Eigen::Vector3d& velocity);

  // One step: `commanded_acceleration` is what the previous command asked for (m/s^2, map).
  void update(const Eigen::Vector3d& velocity, const Eigen::Vector3d& commanded_acceleration,
              double dt_s);

  // One step when the acceleration the vehicle was given at the measurement's time is known
  // (the state predictor's autopilot model, latency and attitude response included): the
  // first-order actuator_time_constant_s model is then not used.
  // `measured_acceleration`, when given, is the acceleration of the measured attitude at the
  // measurement's time (see above) and `yaw_rad` the measured heading; nullptr or non-finite:
  // the model-based observer alone.
  void updateWithApplied(const Eigen::Vector3d& velocity,
                         const Eigen::Vector3d& applied_acceleration, double dt_s,
                         const Eigen::Vector3d* measured_acceleration = nullptr,
                         double yaw_rad = 0.0);

  // d (m/s^2, map); zero when disabled.
  Eigen::Vector3d estimate() const
  {
    return config_.enabled ? estimate_ : Eigen::Vector3d::Zero();
  }

  // Whether the last update used the measured attitude.
  bool attitudeAided() const
  {
    return aided_;
  }

private:
  // A critically damped velocity / disturbance observer with poles at -bandwidth.
  struct Observer
  {
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();
    void reset(const Eigen::Vector3d& v);
    void correct(const Eigen::Vector3d& v, const Eigen::Vector3d& applied, double bandwidth,
                 double clamp, double dt_s);
  };

  void combine(bool aided);

  DisturbanceObserverConfig config_;
  bool initialised_ = false;
  bool aided_ = false;
  Eigen::Vector3d applied_acceleration_ = Eigen::Vector3d::Zero();
  Observer model_;     // on the model's acceleration, at bandwidth_radps
  Observer measured_;  // on the measured attitude's, at attitude_bandwidth_radps
  // Q_slow (a_m - a): a second-order low pass at bandwidth_radps, two first-order stages, in
  // the heading frame (yaw_rad); offset_ is its output in map.
  Eigen::Vector3d offset_stage_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_heading_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate_ = Eigen::Vector3d::Zero();
};

}  // namespace control
}  // namespace surface_teleop
