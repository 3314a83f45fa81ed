// State feedback of paper eq. (16) on the double-integrator model of eq. (15), and the
// decomposition of the acceleration command u into roll, pitch and thrust for the DJI
// ANGLE + THRUST mode. Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace surface_teleop
{
namespace control
{
struct StateFeedbackConfig
{
  // Horizontal gains tuned on the robustness bench with the state prediction on (doc/benchmarks.md,
  // "Robustness"): K_p 3, K_d 4 hold a 2 m/s gust within about 12 cm and stay stable on 50
  // drawn vehicles; K_p 4, K_d 4.5 limit-cycle on the slowest ones. The paper flew 2 and 2.8.
  double kp_horizontal = 3.0;                 // K_p, horizontal axes (1/s^2)
  double kd_horizontal = 4.0;                 // K_d, horizontal axes (1/s)
  double kp_vertical = 2.0;                   // K_p, vertical axis (1/s^2)
  double kd_vertical = 2.5;                   // K_d, vertical axis (1/s)
  double max_tilt_rad = 35.0 * M_PI / 180.0;  // DJI M100 limit
  // Thrust command that balances gravity (DJI THRUST mode), identified on the vehicle: 64.6 % on
  // the simulated 3.4 kg M100 (doc/m100_sim.md, "Vehicle model").
  double hover_thrust_percent = 64.6;
  double min_thrust_percent = 10.0;
  double max_thrust_percent = 100.0;  // the motors' own limit: 1.55 g at the 64.6 % hover
  double gravity_mps2 = 9.80665;
  // Adds the surface's centripetal acceleration to eq. (16) during tele-operation, so that
  // going round a cylinder does not need a radial error of v^2 / (r K_p) to turn (an extension
  // of the paper's law, which is curvature-blind).
  bool curvature_feedforward = true;
};

std::string validate(const StateFeedbackConfig& config);

// eq. (16): u = K_d (v_des - v) + K_p (xi_des - xi) (+ an acceleration feedforward a_ff).
Eigen::Vector3d stateFeedback(const Eigen::Vector3d& xi_des, const Eigen::Vector3d& v_des,
                              const Eigen::Vector3d& xi, const Eigen::Vector3d& v,
                              const StateFeedbackConfig& config,
                              const Eigen::Vector3d& a_ff = Eigen::Vector3d::Zero());

struct AttitudeThrust
{
  double roll_rad = 0.0;   // FLU, positive rolls right side down (moves towards -y body)
  double pitch_rad = 0.0;  // FLU, positive pitches nose down (moves towards +x body)
  double thrust_percent = 0.0;
  bool tilt_limited = false;  // the horizontal acceleration was cut to respect max_tilt_rad
};

// Decomposes u (ENU, m/s^2) at yaw psi into roll, pitch and thrust, with the attitude
// R = Rz(psi) Ry(pitch) Rx(roll): thrust T / m along R e_z equals u + g e_z (ENU form of the
// paper's u = -T/m R e_z + g e_z). Tilt is limited first, keeping the vertical component.
AttitudeThrust toAttitudeThrust(const Eigen::Vector3d& u, double yaw_rad,
                                const StateFeedbackConfig& config);

// The acceleration (ENU, m/s^2) that `attitude` gives at yaw psi: the inverse of
// toAttitudeThrust() once the tilt and thrust limits are applied.
Eigen::Vector3d accelerationOf(const AttitudeThrust& attitude, double yaw_rad,
                               const StateFeedbackConfig& config);

}  // namespace control
}  // namespace surface_teleop
