// Rigid-body translation and yaw of a DJI Matrice 100 as a control engineer models it: the DJI
// attitude loop as a second-order response of roll and pitch (each axis its own time constant)
// with the M100's tilt-rate limit, the yaw rate as a first-order response, a thrust that grows
// with the square of the rotor speed and sags with the battery voltage, saturating motors,
// linear rotor drag plus quadratic frame drag, and ground effect near the floor. Each effect has
// a Config field (doc/m100_sim.md says where each number comes from). Frames: map is ENU, the
// body is FLU, R = Rz(yaw) Ry(pitch) Rx(roll) maps body to map. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>

namespace surface_teleop
{
namespace sim
{
// What the DJI attitude loop is asked to hold (the inner loop's input).
struct AttitudeThrustCommand
{
  double roll_rad = 0.0;   // body roll, positive rolls the right side down
  double pitch_rad = 0.0;  // body pitch, positive pitches the nose down (moves forward)
  double yaw_rate_rad_s = 0.0;
  double thrust_percent = 0.0;  // 0-100 %, through the thrust curve to max_thrust_n
};

class QuadrotorModel
{
public:
  struct Config
  {
    // DJI specs: 2.355 kg airframe without battery, TB47D battery 0.6 kg (2.955 kg ready to
    // fly), plus the NUC7i7 and the stereo rig (about 0.45 kg): 3.4 kg, under the M100's
    // 3.6 kg maximum take-off weight.
    double mass_kg = 3.4;
    double gravity_mps2 = 9.81;
    // Thrust of the four 3510 motors with 1345s (13 in) propellers at 100 % and a full
    // battery: about 2 kg per rotor on 6S, a thrust-to-weight ratio of 2.4 at 3.4 kg.
    double max_thrust_n = 80.0;
    // Thrust curve, the share q of T / T_max = (1 - q) u + q u^2 that is quadratic in the
    // command u = thrust_percent / 100 (PX4's THR_MDL_FAC convention). The ESC sets the rotor
    // speed in proportion to the command and rotor thrust grows as speed^2: q = 1, half the
    // command gives a quarter of the thrust. 0 is a thrust linear in the command.
    double thrust_curve_quadratic_share = 1.0;
    // Voltage sag: at a given command the thrust scales as (V / V_full)^k. An ESC driving its
    // duty cycle open loop turns the rotor in proportion to the voltage, so k = 2 (thrust ~
    // speed^2); 0 is a perfectly regulated supply.
    double thrust_voltage_exponent = 2.0;
    // Linear drag force per m/s of air-relative velocity (rotor drag dominates at low speed).
    double linear_drag_xy_n_s_per_m = 0.6;
    double linear_drag_z_n_s_per_m = 0.9;
    // Frame drag 1/2 rho Cd A |v| v: rho 1.2 kg/m^3, Cd about 1 on a frontal area of about
    // 0.12 m^2 (body, NUC, rig, landing gear) sideways; the rotor discs' plan area upwards.
    double quadratic_drag_xy_n_s2_per_m2 = 0.07;
    double quadratic_drag_z_n_s2_per_m2 = 0.12;
    // DJI attitude loop, second order per axis: w_n = 2 zeta / tau, so that tau is the mean
    // delay of the response (the first moment of its impulse response, as for a first-order
    // lag of time constant tau). Pitch is slower than roll: the NUC and the rig sit forward.
    double roll_time_constant_s = 0.22;
    double pitch_time_constant_s = 0.26;
    double attitude_damping_ratio = 0.7;                // about 5 % overshoot on a step
    double max_tilt_rate_rad_s = 300.0 * M_PI / 180.0;  // M100 spec: max angular velocity
    double yaw_rate_time_constant_s = 0.1;
    double thrust_time_constant_s = 0.03;              // motor and propeller spin-up
    double max_tilt_rad = 35.0 * M_PI / 180.0;         // DJI limit on the roll/pitch setpoints
    double max_yaw_rate_rad_s = 150.0 * M_PI / 180.0;  // DJI limit on the yaw-rate setpoint
    // base_link above the floor when landed (the real frame stands on its skids: 0.148 m on the
    // M100 of urdf/m100.urdf); 0 makes it a point mass resting on its centre.
    double landed_base_height_m = 0.0;
    // Ground effect (Cheeseman and Bennett, 1955): T_IGE / T_OGE = 1 / (1 - (R / 4 z)^2) with
    // R the rotor radius and z the rotor height above the floor, capped where R / 4 z reaches
    // 0.5 (the formula diverges below). 1345s propellers: R = 0.165 m; 0 disables.
    double ground_effect_rotor_radius_m = 0.165;
    double rotor_height_above_base_m = 0.05;  // rotor discs above base_link
  };

  struct State
  {
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();         // base_link in map
    Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();       // in map
    Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  // in map, last step
    double roll_rad = 0.0;
    double pitch_rad = 0.0;
    double yaw_rad = 0.0;
    double roll_rate_rad_s = 0.0;  // Euler-angle rates (the attitude loop's second state)
    double pitch_rate_rad_s = 0.0;
    double yaw_rate_rad_s = 0.0;
    double thrust_n = 0.0;
    bool on_ground = true;
  };

  explicit QuadrotorModel(const Config& config);

  // Places the vehicle at rest on the floor: the floor is at position.z(), base_link stands
  // landed_base_height_m above it.
  void reset(const Eigen::Vector3d& position_m, double yaw_rad);
  // Overrides the state, keeping the floor (tests start a flight in the air with it).
  void setState(const State& state)
  {
    state_ = state;
  }

  // Advances by dt_s. external_force_n (map) is any disturbance force, wind_mps (map) the air
  // velocity that the drag acts against.
  void step(const AttitudeThrustCommand& command, const Eigen::Vector3d& external_force_n,
            const Eigen::Vector3d& wind_mps, double dt_s);

  const State& state() const
  {
    return state_;
  }
  const Config& config() const
  {
    return config_;
  }
  double floorHeight() const
  {
    return floor_height_m_;
  }
  // Height of base_link when the vehicle stands on the floor.
  double landedHeight() const
  {
    return floor_height_m_ + config_.landed_base_height_m;
  }

  // Rotation FLU body -> ENU map.
  Eigen::Quaterniond orientation() const;
  // Angular velocity of the body, in the body frame (what a gyro measures).
  Eigen::Vector3d angularVelocityBody() const;
  // Specific force in the body frame (what an accelerometer measures): R^T (a + g e_z).
  Eigen::Vector3d specificForceBody() const;
  // Command that balances gravity when level, out of ground effect, on a full battery.
  double hoverThrustPercent() const;
  // Thrust (N) at a command (0-100 %), out of ground effect, on a full battery.
  double thrustAtCommand(double thrust_percent) const;
  // Ground-effect thrust factor (>= 1) at the vehicle's current height.
  double groundEffectFactor() const;

  // The battery's voltage over its full-charge voltage, for the voltage sag (1: full).
  void setSupplyVoltageRatio(double ratio)
  {
    supply_voltage_ratio_ = ratio;
  }

private:
  Config config_;
  State state_;
  double floor_height_m_ = 0.0;
  double supply_voltage_ratio_ = 1.0;
};

// The command (0-100 %) that gives thrust_fraction of max_thrust_n through the thrust curve of
// quadratic share q: the inverse of (1 - q) u + q u^2. Shared with the autopilot's own model.
double commandForThrustFraction(double thrust_fraction, double quadratic_share);

// Empty when valid, else the first offending field and why.
std::string validate(const QuadrotorModel::Config& config);

}  // namespace sim
}  // namespace surface_teleop
