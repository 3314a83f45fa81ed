#include "surface_teleop/control/state_predictor.h"

#include "../sim/config_check.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace surface_teleop
{
namespace control
{
namespace
{
// Integration step of the model: well below the fastest modelled response (w_n up to 2 zeta /
// 0.05 s) and cheap (a 0.3 s horizon is 120 steps).
constexpr double kModelStepS = 0.0025;
// Poses whose latency the median runs over: 0.5-1 s of odometry, so one late message (a
// scheduler hiccup) does not move the horizon.
constexpr std::size_t kLatencyWindow = 50;
// The measured latency is clamped to the range localization_latency_s is validated in.
constexpr double kMaxLatencyS = 0.5;
}  // namespace

std::string validate(const StatePredictorConfig& c)
{
  return sim::ConfigCheck()
      .inRange("localization_latency_s", c.localization_latency_s, 0.0, kMaxLatencyS)
      .inRange("command_latency_s", c.command_latency_s, 0.0, 0.5)
      .inRange("lookahead_s", c.lookahead_s, 0.0, 0.5)
      .inRange("attitude_time_constant_s", c.attitude_time_constant_s, 0.02, 1.0)
      .inRange("attitude_damping_ratio", c.attitude_damping_ratio, 0.3, 2.0)
      .inRange("vertical_time_constant_s", c.vertical_time_constant_s, 0.0, 1.0)
      .nested("identification", validate(c.identification))
      .error();
}

StatePredictor::StatePredictor(const StatePredictorConfig& config)
  : config_(config),
    localization_latency_s_(config.localization_latency_s),
    time_constant_s_(config.attitude_time_constant_s),
    command_latency_s_(config.command_latency_s),
    identifier_(config.identification, config.attitude_damping_ratio)
{
}

namespace
{
// A horizontal map vector in the heading frame of `yaw_rad` (x forward, y left): the frame of
// the autopilot's pitch and roll responses.
Eigen::Vector2d toHeading(const Eigen::Vector2d& map, double yaw_rad)
{
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  return Eigen::Vector2d(c * map.x() + s * map.y(), -s * map.x() + c * map.y());
}
}  // namespace

void StatePredictor::measuredAcceleration(const Eigen::Vector2d& acceleration, double yaw_rad)
{
  identifier_.measured(stamp_s_, toHeading(acceleration, yaw_rad));
  if (!identifier_.ready())
    return;
  // One response for both axes (the model runs in map): the mean of the pitch and roll ones.
  time_constant_s_ = identifier_.meanTimeConstant();
  command_latency_s_ = std::clamp(identifier_.meanDelay() - localization_latency_s_, 0.0, 0.5);
}

void StatePredictor::observeLatency(double latency_s)
{
  if (!config_.measure_localization_latency || !std::isfinite(latency_s) || latency_s < 0.0)
    return;
  latency_samples_.push_back(std::min(latency_s, kMaxLatencyS));
  if (latency_samples_.size() > kLatencyWindow)
    latency_samples_.pop_front();
  std::vector<double> sorted(latency_samples_.begin(), latency_samples_.end());
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  localization_latency_s_ = *middle;
}

void StatePredictor::reset()
{
  commands_.clear();
  model_ = Model();
  applied_.setZero();
  yaw_rate_radps_ = 0.0;
  started_ = false;
  identifier_.pause();  // the vehicle stays the same: what was learnt is kept
}

double StatePredictor::horizon() const
{
  return config_.enabled ? localization_latency_s_ + command_latency_s_ + config_.lookahead_s : 0.0;
}

Eigen::Vector3d StatePredictor::inputAt(double t_s) const
{
  // The last command the autopilot acts on at t_s (commands are in effective-time order).
  Eigen::Vector3d input = Eigen::Vector3d::Zero();
  for (const Command& c : commands_)
  {
    if (c.effective_s > t_s + 1e-9)
      break;
    input = c.acceleration;
  }
  return input;
}

void StatePredictor::step(const Eigen::Vector3d& input, double dt_s, Model* m) const
{
  const double zeta = config_.attitude_damping_ratio;
  const double w = 2.0 * zeta / time_constant_s_;
  for (int axis = 0; axis < 2; ++axis)
  {
    m->jerk[axis] +=
        dt_s * (w * w * (input[axis] - m->acceleration[axis]) - 2.0 * zeta * w * m->jerk[axis]);
    m->acceleration[axis] += dt_s * m->jerk[axis];
  }
  const double tau_z = config_.vertical_time_constant_s;
  m->acceleration.z() +=
      (tau_z > 0.0 ? std::min(1.0, dt_s / tau_z) : 1.0) * (input.z() - m->acceleration.z());
}

void StatePredictor::advance(double stamp_s)
{
  if (!started_)
  {
    stamp_s_ = stamp_s;
    started_ = true;
    return;
  }
  for (double t = stamp_s_; t < stamp_s - 1e-9;)
  {
    const double h = std::min(kModelStepS, stamp_s - t);
    step(inputAt(t), h, &model_);
    t += h;
  }
  stamp_s_ = std::max(stamp_s_, stamp_s);
  applied_ = model_.acceleration;
  // Keep the command in effect now and the later ones.
  while (commands_.size() > 1 && commands_[1].effective_s <= stamp_s_ + 1e-9)
    commands_.pop_front();
}

double StatePredictor::predictYaw(double yaw_rad) const
{
  if (!config_.enabled)
    return yaw_rad;
  return yaw_rad + yaw_rate_radps_ * (horizon() + time_constant_s_);
}

void StatePredictor::commanded(const Eigen::Vector3d& acceleration, double yaw_rate_radps,
                               double acting_yaw_rad)
{
  yaw_rate_radps_ = yaw_rate_radps;
  const double effective = stamp_s_ + localization_latency_s_ + command_latency_s_;
  identifier_.commanded(stamp_s_, toHeading(acceleration.head<2>(), acting_yaw_rad));
  // A repeated stamp replaces its own command rather than queueing a second one.
  while (!commands_.empty() && commands_.back().effective_s >= effective - 1e-9)
    commands_.pop_back();
  commands_.push_back(Command{effective, acceleration});
}

void StatePredictor::predict(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                             const Eigen::Vector3d& disturbance,
                             Eigen::Vector3d* predicted_position,
                             Eigen::Vector3d* predicted_velocity) const
{
  Eigen::Vector3d p = position;
  Eigen::Vector3d v = velocity;
  Model m = model_;
  const double end = stamp_s_ + horizon();
  for (double t = stamp_s_; t < end - 1e-9;)
  {
    const double h = std::min(kModelStepS, end - t);
    const Eigen::Vector3d a_before = m.acceleration;
    step(inputAt(t), h, &m);
    // Trapezoidal in the acceleration: second-order accurate over the horizon.
    const Eigen::Vector3d a = 0.5 * (a_before + m.acceleration) + disturbance;
    p += h * v + 0.5 * h * h * a;
    v += h * a;
    t += h;
  }
  *predicted_position = p;
  *predicted_velocity = v;
}

}  // namespace control
}  // namespace surface_teleop
