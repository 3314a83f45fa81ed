// Forward prediction of the vehicle's state over the loop's known latencies (a Smith-predictor
// -like compensation, an extension of the paper's controller). The pose the controller gets is
// localization_latency_s old, and a setpoint sent now acts command_latency_s later through the
// autopilot's attitude response; eq. (16) on the measured state therefore answers an error that
// is about 0.1-0.2 s old, and with the M100's 0.2-0.35 s attitude response the loop limit-cycles
// (doc/benchmarks.md, "Robustness"). The predictor keeps the acceleration commands it was given,
// runs them through a model of the autopilot (the command latency, then a second-order response
// on the horizontal axes, first-order on the vertical one) and integrates the model's
// acceleration plus the disturbance estimate from the measured state over
// localization_latency_s + command_latency_s + lookahead_s: the state the next command acts on.
// The model's acceleration at the measurement time is also what the disturbance observer needs.
// Not thread-safe: one instance per control loop.
#pragma once

#include "surface_teleop/control/response_identifier.h"

#include <Eigen/Core>

#include <deque>
#include <string>

namespace surface_teleop
{
namespace control
{
struct StatePredictorConfig
{
  bool enabled = true;
  // From the pose's stamp to the controller's step (the ground-truth stand-in's 50 ms; the
  // state estimator's own few ms on the VO). With measure_localization_latency, only until the
  // first pose's latency is known.
  double localization_latency_s = 0.05;
  // Take the localization latency as the median of the last poses' (arrival - stamp), the
  // observeLatency() samples: one controller serves localizations of different latencies (the
  // estimator's output is a few ms old, a motion-capture stand-in 50 ms).
  bool measure_localization_latency = true;
  // From a setpoint sent to the autopilot acting on it (the DJI link and the flight controller:
  // 20-100 ms; the middle of that range).
  double command_latency_s = 0.06;
  // Beyond the latencies, the state is taken this much further ahead along the model with the
  // last command held: it turns part of the attitude lag into a lead.
  double lookahead_s = 0.0;
  // The autopilot's horizontal response (roll and pitch, second order with w_n = 2 zeta / tau:
  // tau is the response's mean delay) and its vertical (thrust) response, first order.
  double attitude_time_constant_s = 0.24;
  double attitude_damping_ratio = 0.7;
  double vertical_time_constant_s = 0.05;
  // Online identification of attitude_time_constant_s and command_latency_s from the measured
  // attitude (response_identifier.h); the configured values hold until it is ready.
  ResponseIdentifierConfig identification;
};

std::string validate(const StatePredictorConfig& config);

class StatePredictor
{
public:
  explicit StatePredictor(const StatePredictorConfig& config = StatePredictorConfig());

  // Forgets the commands and restarts the model at zero acceleration (on the ground, in a task).
  void reset();

  // Advances the autopilot model to the measurement stamp `stamp_s` (non-decreasing).
  void advance(double stamp_s);

  // The model's acceleration (map, m/s^2) at the last advance() stamp: what the vehicle was
  // given at the time of the measurement.
  Eigen::Vector3d appliedAcceleration() const
  {
    return applied_;
  }

  // The state at stamp + horizon from the state measured at the last advance() stamp, with
  // `disturbance` (m/s^2) acting on top of the model's acceleration. Disabled: unchanged.
  void predict(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
               const Eigen::Vector3d& disturbance, Eigen::Vector3d* predicted_position,
               Eigen::Vector3d* predicted_velocity) const;

  // The heading at which the roll and pitch sent now will act: the measured yaw advanced at the
  // last commanded yaw rate over the horizon and the attitude response's mean delay (in a spin
  // at 0.5 rad/s the vehicle turns by 10 deg over them, and the tilt sent for the measured yaw
  // pushes 10 deg off; the loop's margin loses as much). Disabled: unchanged.
  double predictYaw(double yaw_rad) const;

  // The acceleration (map, m/s^2) and yaw rate (rad/s) commanded at the step of the last
  // advance() stamp, and the heading the attitude was sent for (the response identification
  // learns the pitch and roll responses in its frame).
  void commanded(const Eigen::Vector3d& acceleration, double yaw_rate_radps,
                 double acting_yaw_rad = 0.0);

  // The horizontal acceleration of the attitude measured at the last advance() stamp (map,
  // m/s^2) and the measured heading: what the response identification learns from.
  void measuredAcceleration(const Eigen::Vector2d& acceleration, double yaw_rad);

  // The attitude time constant and command latency in use (s): identified once the
  // identification is ready, else configured.
  double attitudeTimeConstant() const
  {
    return time_constant_s_;
  }
  double commandLatency() const
  {
    return command_latency_s_;
  }
  const ResponseIdentifier& identifier() const
  {
    return identifier_;
  }

  // One pose's latency (its arrival minus its stamp, s); used with measure_localization_latency.
  // Non-finite or negative samples (clocks of different hosts) are ignored.
  void observeLatency(double latency_s);

  // The localization latency in use (s): measured or localization_latency_s.
  double localizationLatency() const
  {
    return localization_latency_s_;
  }

  // localizationLatency() + command_latency_s + lookahead_s (0 when disabled).
  double horizon() const;

private:
  struct Command
  {
    double effective_s;  // measurement-stamp time at which the autopilot acts on it
    Eigen::Vector3d acceleration;
  };
  struct Model
  {
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
    Eigen::Vector3d jerk = Eigen::Vector3d::Zero();  // horizontal axes only
  };

  Eigen::Vector3d inputAt(double t_s) const;
  void step(const Eigen::Vector3d& input, double dt_s, Model* model) const;

  StatePredictorConfig config_;
  double localization_latency_s_;
  double time_constant_s_;
  double command_latency_s_;
  ResponseIdentifier identifier_;
  std::deque<double> latency_samples_;
  std::deque<Command> commands_;
  Model model_;
  Eigen::Vector3d applied_ = Eigen::Vector3d::Zero();
  double yaw_rate_radps_ = 0.0;
  double stamp_s_ = 0.0;
  bool started_ = false;
};

}  // namespace control
}  // namespace surface_teleop
