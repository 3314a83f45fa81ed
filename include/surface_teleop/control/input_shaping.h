// Operator input shaping, paper eq. (9): each tangential component is saturated to v_max and
// dead-zoned below v_min, so |v_des,i| is in {0} U [v_min, v_max].
// Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>

#include <string>

namespace surface_teleop
{
namespace control
{
// DJI Matrice 100: its descent speed (4 m/s; ascent 5 m/s) bounds any speed along a surface,
// since a tangential direction may be vertical.
constexpr double kM100MaxDescentSpeedMps = 4.0;

struct InputShapingConfig
{
  double max_speed_mps = 0.5;        // v_max (paper Section IV)
  double min_speed_mps = 0.05;       // v_min, the dead zone
  double max_yaw_rate_radps = 0.5;   // omega_max (paper Section IV)
  double min_yaw_rate_radps = 0.02;  // dead zone on the yaw rate
  // Slew limit on the shaped tangential velocity (m/s^2; 0: the paper's step). An extension: a
  // stick reversal asked the loop for a 1 m/s step, and on the tunnel's sloped sides the thrust
  // delivers the step's vertical part within tens of ms while the tilt's horizontal part lags
  // 0.2-0.35 s: the acceleration points off the surface for that long (doc/benchmarks.md,
  // "robustness").
  double max_acceleration_mps2 = 0.5;
};

// Returns an empty string when the config is usable, else which field is wrong and why.
std::string validate(const InputShapingConfig& config);

// eq. (9) on one component: 0 below v_min, clamped to +-v_max above.
double shapeComponent(double value, double min_abs, double max_abs);

// eq. (8)-(9): v_des^t in the tangential basis (e2, e3).
Eigen::Vector2d shapeTangentialVelocity(const Eigen::Vector2d& v_t, const InputShapingConfig& c);

// `current` moved towards `target` by at most max_acceleration_mps2 * dt_s (unchanged target
// when the limit is 0 or dt_s is not positive).
Eigen::Vector2d slewTangentialVelocity(const Eigen::Vector2d& current,
                                       const Eigen::Vector2d& target, double dt_s,
                                       const InputShapingConfig& c);

// omega_des in [-omega_max, omega_max] (Section II, orientation modes).
double shapeYawRate(double yaw_rate, const InputShapingConfig& config);

}  // namespace control
}  // namespace surface_teleop
