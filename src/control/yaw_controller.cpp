#include "surface_teleop/control/yaw_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace surface_teleop
{
namespace control
{
std::string validate(const YawControllerConfig& c)
{
  std::ostringstream out;
  if (!(c.kp_yaw > 0.0) || !std::isfinite(c.kp_yaw))
    out << "kp_yaw must be positive (got " << c.kp_yaw << ")";
  else if (!(c.max_yaw_rate_radps > 0.0) || !(c.max_yaw_rate_radps <= 150.0 * M_PI / 180.0 + 1e-9))
    out << "max_yaw_rate_radps must be in (0, 150 deg/s], the M100's limit (got "
        << c.max_yaw_rate_radps << ")";
  return out.str();
}

double wrapAngle(double angle_rad)
{
  double a = std::remainder(angle_rad, 2.0 * M_PI);
  if (a <= -M_PI)
    a += 2.0 * M_PI;
  return a;
}

YawController::YawController(const YawControllerConfig& config) : config_(config) {}

void YawController::reset(double current_yaw_rad)
{
  psi_ini_rad_ = wrapAngle(current_yaw_rad);
  psi_des_rad_ = 0.0;  // eq. (17)
  reference_rad_ = psi_ini_rad_;
  automatic_active_ = false;
  initialised_ = true;
}

double YawController::update(OrientationMode mode, double omega_des_radps, double current_yaw_rad,
                             bool has_automatic_yaw, double automatic_yaw_rad, double dt_s,
                             double automatic_yaw_rate_radps)
{
  if (!initialised_)
    reset(current_yaw_rad);
  const bool automatic = mode == OrientationMode::kAutomatic && has_automatic_yaw;
  if (automatic != automatic_active_)
  {
    // A mode switch restarts eq. (17); absolute mode starts from where the MAV points now.
    if (!automatic)
      psi_ini_rad_ = wrapAngle(current_yaw_rad);
    psi_des_rad_ = 0.0;
    automatic_active_ = automatic;
  }
  psi_des_rad_ = wrapAngle(psi_des_rad_ + omega_des_radps * dt_s);  // eq. (18)
  const double psi_ini = automatic ? automatic_yaw_rad : psi_ini_rad_;
  reference_rad_ = wrapAngle(psi_ini + psi_des_rad_);
  // eq. (19), on the wrapped error so that the MAV turns the short way.
  double rate = config_.kp_yaw * wrapAngle(reference_rad_ - current_yaw_rad);
  if (config_.feedforward_operator_rate)
    rate += omega_des_radps;
  if (automatic && config_.feedforward_automatic_rate)
    rate += automatic_yaw_rate_radps;
  return std::clamp(rate, -config_.max_yaw_rate_radps, config_.max_yaw_rate_radps);
}

}  // namespace control
}  // namespace surface_teleop
