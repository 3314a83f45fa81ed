// Rigid-body translation and yaw of a DJI Matrice 100, with the DJI attitude loop reduced to a
// first-order response of roll and pitch to their setpoints and of the yaw rate to its
// setpoint. Frames: map is ENU, the body is FLU, R = Rz(yaw) Ry(pitch) Rx(roll) maps body to
// map. Not thread-safe.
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
  double thrust_percent = 0.0;  // 0-100 % of max_thrust_n
};

class QuadrotorModel
{
public:
  struct Config
  {
    // An M100 (2.4 kg with TB47D battery) carrying a NUC and the stereo rig.
    double mass_kg = 3.0;
    double gravity_mps2 = 9.81;
    // Thrust at 100 %; chosen so that mass_kg hovers at exactly 40 %, the controller's
    // default hover_thrust_percent: 3.0 kg * 9.81 m/s^2 / 0.40 = 73.575 N. Change both together.
    double max_thrust_n = 3.0 * 9.81 / 0.40;
    // Linear drag force per m/s of air-relative velocity (rotor drag dominates at low speed).
    double linear_drag_xy_n_s_per_m = 0.6;
    double linear_drag_z_n_s_per_m = 0.9;
    double attitude_time_constant_s = 0.2;  // roll/pitch first-order response
    double yaw_rate_time_constant_s = 0.1;
    double thrust_time_constant_s = 0.03;              // motor and propeller spin-up
    double max_tilt_rad = 35.0 * M_PI / 180.0;         // DJI limit on the roll/pitch setpoints
    double max_yaw_rate_rad_s = 150.0 * M_PI / 180.0;  // DJI limit on the yaw-rate setpoint
    // base_link above the floor when landed (the real frame stands on its skids: 0.148 m on the
    // M100 of urdf/m100.urdf); 0 makes it a point mass resting on its centre.
    double landed_base_height_m = 0.0;
  };

  struct State
  {
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();         // base_link in map
    Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();       // in map
    Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  // in map, last step
    double roll_rad = 0.0;
    double pitch_rad = 0.0;
    double yaw_rad = 0.0;
    double roll_rate_rad_s = 0.0;  // Euler-angle rates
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
  // Thrust that balances gravity when level.
  double hoverThrustPercent() const;

private:
  Config config_;
  State state_;
  double floor_height_m_ = 0.0;
};

// Empty when valid, else the first offending field and why.
std::string validate(const QuadrotorModel::Config& config);

}  // namespace sim
}  // namespace surface_teleop
