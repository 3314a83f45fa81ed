// Disturbance observer: estimates the acceleration that the vehicle gets beyond what it was
// commanded (wind, drag, payload imbalance, a hover thrust that is not exactly right) from the
// measured velocity, so that eq. (16) can cancel it. An extension of the paper's controller,
// whose purely proportional-derivative law leaves a steady error of d / K_p under a constant
// disturbance d (the upward bias of the paper's cylinder flight).
//
// Model: v' = a + d, where a is the commanded acceleration passed through the autopilot's
// first-order attitude response and d is a slowly varying disturbance; a second-order observer
// (poles at -bandwidth) tracks v and d. Not thread-safe: one instance per control loop.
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
  void updateWithApplied(const Eigen::Vector3d& velocity,
                         const Eigen::Vector3d& applied_acceleration, double dt_s);

  // d (m/s^2, map); zero when disabled.
  Eigen::Vector3d estimate() const
  {
    return config_.enabled ? disturbance_ : Eigen::Vector3d::Zero();
  }

private:
  void correct(const Eigen::Vector3d& velocity, double dt_s);

  DisturbanceObserverConfig config_;
  bool initialised_ = false;
  Eigen::Vector3d velocity_estimate_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d applied_acceleration_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_ = Eigen::Vector3d::Zero();
};

}  // namespace control
}  // namespace surface_teleop
