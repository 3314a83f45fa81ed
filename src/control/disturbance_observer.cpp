#include "surface_teleop/control/disturbance_observer.h"

#include <cmath>
#include <sstream>

namespace surface_teleop
{
namespace control
{
std::string validate(const DisturbanceObserverConfig& c)
{
  std::ostringstream out;
  if (!(c.bandwidth_radps > 0.0) || !(c.bandwidth_radps <= 20.0))
    out << "bandwidth_radps must be in (0, 20] (got " << c.bandwidth_radps << ")";
  else if (!(c.max_estimate_mps2 >= 0.0) || !std::isfinite(c.max_estimate_mps2))
    out << "max_estimate_mps2 must be >= 0 (got " << c.max_estimate_mps2 << ")";
  else if (!(c.actuator_time_constant_s >= 0.0) || !(c.actuator_time_constant_s <= 2.0))
    out << "actuator_time_constant_s must be in [0, 2] (got " << c.actuator_time_constant_s << ")";
  return out.str();
}

DisturbanceObserver::DisturbanceObserver(const DisturbanceObserverConfig& config) : config_(config)
{
}

void DisturbanceObserver::reset(const Eigen::Vector3d& velocity)
{
  velocity_estimate_ = velocity;
  applied_acceleration_.setZero();
  disturbance_.setZero();
  initialised_ = true;
}

void DisturbanceObserver::update(const Eigen::Vector3d& velocity,
                                 const Eigen::Vector3d& commanded_acceleration, double dt_s)
{
  if (!initialised_)
    reset(velocity);
  if (!(dt_s > 0.0))
    return;
  // The autopilot reaches the commanded attitude with a first-order lag.
  const double tau = config_.actuator_time_constant_s;
  applied_acceleration_ += (tau > 0.0 ? std::min(1.0, dt_s / tau) : 1.0) *
                           (commanded_acceleration - applied_acceleration_);
  correct(velocity, dt_s);
}

void DisturbanceObserver::updateWithApplied(const Eigen::Vector3d& velocity,
                                            const Eigen::Vector3d& applied_acceleration,
                                            double dt_s)
{
  if (!initialised_)
    reset(velocity);
  if (!(dt_s > 0.0))
    return;
  applied_acceleration_ = applied_acceleration;
  correct(velocity, dt_s);
}

void DisturbanceObserver::correct(const Eigen::Vector3d& velocity, double dt_s)
{
  // Critically damped observer: gains 2 w and w^2.
  const double w = config_.bandwidth_radps;
  const Eigen::Vector3d innovation = velocity - velocity_estimate_;
  velocity_estimate_ += dt_s * (applied_acceleration_ + disturbance_ + 2.0 * w * innovation);
  disturbance_ += dt_s * w * w * innovation;
  disturbance_ =
      disturbance_.cwiseMax(-config_.max_estimate_mps2).cwiseMin(config_.max_estimate_mps2);
}

}  // namespace control
}  // namespace surface_teleop
