#include "surface_teleop/control/input_shaping.h"

#include <cmath>
#include <sstream>

namespace surface_teleop
{
namespace control
{
std::string validate(const InputShapingConfig& c)
{
  std::ostringstream out;
  if (!(c.max_speed_mps > 0.0) || !(c.max_speed_mps <= kM100MaxDescentSpeedMps))
    out << "max_speed_mps must be in (0, " << kM100MaxDescentSpeedMps
        << "] m/s, the M100's descent speed: a tangential direction may be vertical (got "
        << c.max_speed_mps << ")";
  else if (!(c.min_speed_mps > 0.0) || !(c.min_speed_mps < c.max_speed_mps))
    out << "min_speed_mps must be in (0, max_speed_mps) as eq. (9) requires (got "
        << c.min_speed_mps << ")";
  else if (!(c.max_yaw_rate_radps > 0.0) || !std::isfinite(c.max_yaw_rate_radps))
    out << "max_yaw_rate_radps must be positive (got " << c.max_yaw_rate_radps << ")";
  else if (!(c.min_yaw_rate_radps >= 0.0) || !(c.min_yaw_rate_radps < c.max_yaw_rate_radps))
    out << "min_yaw_rate_radps must be in [0, max_yaw_rate_radps) (got " << c.min_yaw_rate_radps
        << ")";
  else if (!(c.max_acceleration_mps2 >= 0.0) || !std::isfinite(c.max_acceleration_mps2))
    out << "max_acceleration_mps2 must be >= 0 (0: no slew limit; got " << c.max_acceleration_mps2
        << ")";
  return out.str();
}

double shapeComponent(double value, double min_abs, double max_abs)
{
  if (!std::isfinite(value) || std::abs(value) < min_abs)
    return 0.0;
  return std::copysign(std::min(std::abs(value), max_abs), value);
}

Eigen::Vector2d shapeTangentialVelocity(const Eigen::Vector2d& v_t, const InputShapingConfig& c)
{
  return Eigen::Vector2d(shapeComponent(v_t.x(), c.min_speed_mps, c.max_speed_mps),
                         shapeComponent(v_t.y(), c.min_speed_mps, c.max_speed_mps));
}

Eigen::Vector2d slewTangentialVelocity(const Eigen::Vector2d& current,
                                       const Eigen::Vector2d& target, double dt_s,
                                       const InputShapingConfig& c)
{
  if (!(c.max_acceleration_mps2 > 0.0) || !(dt_s > 0.0) || !current.allFinite())
    return target;
  const Eigen::Vector2d delta = target - current;
  const double step = c.max_acceleration_mps2 * dt_s;
  const double norm = delta.norm();
  return norm > step ? Eigen::Vector2d(current + delta * (step / norm)) : target;
}

double shapeYawRate(double yaw_rate, const InputShapingConfig& c)
{
  return shapeComponent(yaw_rate, c.min_yaw_rate_radps, c.max_yaw_rate_radps);
}

}  // namespace control
}  // namespace surface_teleop
