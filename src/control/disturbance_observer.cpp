#include "surface_teleop/control/disturbance_observer.h"

#include <Eigen/Geometry>

#include <algorithm>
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
  else if (!(c.attitude_bandwidth_radps == 0.0 || (c.attitude_bandwidth_radps > c.bandwidth_radps &&
                                                   c.attitude_bandwidth_radps <= 30.0)))
    out << "attitude_bandwidth_radps must be 0 (off) or in (bandwidth_radps, 30] (got "
        << c.attitude_bandwidth_radps << ", bandwidth_radps " << c.bandwidth_radps << ")";
  return out.str();
}

DisturbanceObserver::DisturbanceObserver(const DisturbanceObserverConfig& config) : config_(config)
{
}

void DisturbanceObserver::Observer::reset(const Eigen::Vector3d& v)
{
  velocity = v;
  disturbance.setZero();
}

void DisturbanceObserver::Observer::correct(const Eigen::Vector3d& v,
                                            const Eigen::Vector3d& applied, double w, double clamp,
                                            double dt_s)
{
  // Critically damped: gains 2 w and w^2. Beyond w = 0.5 / dt the explicit step of the 2 w gain
  // would overshoot (at 100 Hz that is 50 rad/s, beyond the validated 30).
  w = std::min(w, 0.5 / dt_s);
  const Eigen::Vector3d innovation = v - velocity;
  velocity += dt_s * (applied + disturbance + 2.0 * w * innovation);
  disturbance += dt_s * w * w * innovation;
  disturbance = disturbance.cwiseMax(-clamp).cwiseMin(clamp);  // no wind-up beyond the clamp
}

void DisturbanceObserver::reset(const Eigen::Vector3d& velocity)
{
  applied_acceleration_.setZero();
  model_.reset(velocity);
  measured_.reset(velocity);
  offset_stage_.setZero();
  offset_heading_.setZero();
  offset_.setZero();
  estimate_.setZero();
  aided_ = false;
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
  model_.correct(velocity, applied_acceleration_, config_.bandwidth_radps,
                 config_.max_estimate_mps2, dt_s);
  combine(false);
}

void DisturbanceObserver::updateWithApplied(const Eigen::Vector3d& velocity,
                                            const Eigen::Vector3d& applied_acceleration,
                                            double dt_s,
                                            const Eigen::Vector3d* measured_acceleration,
                                            double yaw_rad)
{
  if (!initialised_)
    reset(velocity);
  if (!(dt_s > 0.0))
    return;
  applied_acceleration_ = applied_acceleration;
  model_.correct(velocity, applied_acceleration_, config_.bandwidth_radps,
                 config_.max_estimate_mps2, dt_s);
  const bool aided = config_.attitude_bandwidth_radps > 0.0 && measured_acceleration &&
                     measured_acceleration->allFinite();
  if (aided)
  {
    // The offset is filtered in the heading frame: an attitude bias is fixed to the body, and
    // in a spin it would turn in map faster than the filter follows.
    const Eigen::AngleAxisd heading(std::isfinite(yaw_rad) ? yaw_rad : 0.0,
                                    Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d difference =
        heading.inverse() * (*measured_acceleration - applied_acceleration_);
    if (!aided_)
    {
      // (Re)starting the aided path: continue from the model-based estimate.
      offset_stage_ = offset_heading_ = difference;
      measured_.velocity = velocity;
      measured_.disturbance = model_.disturbance - heading * offset_heading_;
    }
    // Its own clamp is wider: it carries the offset's opposite as well as d.
    measured_.correct(velocity, *measured_acceleration, config_.attitude_bandwidth_radps,
                      2.0 * config_.max_estimate_mps2, dt_s);
    const double k = std::min(1.0, dt_s * config_.bandwidth_radps);
    offset_stage_ += k * (difference - offset_stage_);
    offset_heading_ += k * (offset_stage_ - offset_heading_);
    offset_ = heading * offset_heading_;
  }
  combine(aided);
}

void DisturbanceObserver::combine(bool aided)
{
  aided_ = aided;
  // The vertical axis answers through the thrust (tens of ms, no attitude to measure): the
  // model-based estimate alone there.
  Eigen::Vector3d d = model_.disturbance;
  if (aided_)
    d.head<2>() = measured_.disturbance.head<2>() + offset_.head<2>();
  const double m = config_.max_estimate_mps2;
  estimate_ = d.cwiseMax(-m).cwiseMin(m);
}

}  // namespace control
}  // namespace surface_teleop
