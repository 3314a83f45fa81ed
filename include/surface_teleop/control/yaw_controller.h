// Yaw of the paper's two orientation modes, eqs. (17)-(19): absolute (reference initialised at
// the current yaw) and automatic (reference given by the surface). The operator's yaw rate
// moves the reference; a proportional law gives the yaw-rate command.
// Not thread-safe: one instance per control loop.
#pragma once

#include <string>

namespace surface_teleop
{
namespace control
{
enum class OrientationMode
{
  kAbsolute = 0,
  kAutomatic = 1
};

struct YawControllerConfig
{
  double kp_yaw = 1.5;              // k_psi of eq. (19) (1/s)
  double max_yaw_rate_radps = 1.0;  // command limit (the M100 accepts up to 150 deg/s)
  // Adds omega_des to eq. (19) so that a spin does not lag by omega / k_psi (an extension of
  // the paper's purely proportional law).
  bool feedforward_operator_rate = true;
  // Adds the rate of the automatic reference itself (a MAV circling a cylinder turns at
  // v_theta / r): without it the heading trails by that rate / k_psi, 12 deg at 0.5 m/s on a
  // 1.5 m cylinder (an extension).
  bool feedforward_automatic_rate = true;
};

std::string validate(const YawControllerConfig& config);

// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);

class YawController
{
public:
  explicit YawController(const YawControllerConfig& config = YawControllerConfig());

  // Restarts from the current yaw: psi_ini = psi_c, psi_des = 0, eq. (17).
  void reset(double current_yaw_rad);

  // One step of eqs. (18)-(19). `automatic_yaw_rad` is the surface's reference when
  // `has_automatic_yaw`, and `automatic_yaw_rate_radps` its rate of change; without it the
  // automatic mode falls back to absolute. Returns the yaw-rate command (rad/s).
  double update(OrientationMode mode, double omega_des_radps, double current_yaw_rad,
                bool has_automatic_yaw, double automatic_yaw_rad, double dt_s,
                double automatic_yaw_rate_radps = 0.0);

  // psi_ini + psi_des of the last update (rad, wrapped).
  double reference() const
  {
    return reference_rad_;
  }

private:
  YawControllerConfig config_;
  bool initialised_ = false;
  bool automatic_active_ = false;
  double psi_ini_rad_ = 0.0;
  double psi_des_rad_ = 0.0;
  double reference_rad_ = 0.0;
};

}  // namespace control
}  // namespace surface_teleop
