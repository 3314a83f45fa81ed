#include "surface_teleop/sim/quadrotor_model.h"

#include "config_check.h"
#include "sim_math.h"

#include <algorithm>

namespace surface_teleop
{
namespace sim
{
namespace
{
// Exact discretisation of x' = (target - x) / tau over dt: the step response reaches
// 1 - exp(-1) = 63 % after tau whatever the physics rate.
double firstOrderGain(double dt_s, double tau_s)
{
  return 1.0 - std::exp(-dt_s / tau_s);
}
}  // namespace

QuadrotorModel::QuadrotorModel(const Config& config) : config_(config)
{
  reset(Eigen::Vector3d::Zero(), 0.0);
}

void QuadrotorModel::reset(const Eigen::Vector3d& position_m, double yaw_rad)
{
  state_ = State();
  state_.position_m = position_m;
  state_.position_m.z() += config_.landed_base_height_m;
  state_.yaw_rad = wrapAngle(yaw_rad);
  floor_height_m_ = position_m.z();
}

void QuadrotorModel::step(const AttitudeThrustCommand& command,
                          const Eigen::Vector3d& external_force_n, const Eigen::Vector3d& wind_mps,
                          double dt_s)
{
  State& s = state_;
  const Config& c = config_;

  // Standing on its legs, the vehicle cannot tilt; the attitude loop starts from level.
  const double roll_target = s.on_ground ? 0.0 : clamp(command.roll_rad, c.max_tilt_rad);
  const double pitch_target = s.on_ground ? 0.0 : clamp(command.pitch_rad, c.max_tilt_rad);
  const double yaw_rate_target =
      s.on_ground ? 0.0 : clamp(command.yaw_rate_rad_s, c.max_yaw_rate_rad_s);
  const double thrust_target =
      std::min(std::max(command.thrust_percent, 0.0), 100.0) / 100.0 * c.max_thrust_n;

  const double k_att = firstOrderGain(dt_s, c.attitude_time_constant_s);
  const double roll_next = s.roll_rad + k_att * (roll_target - s.roll_rad);
  const double pitch_next = s.pitch_rad + k_att * (pitch_target - s.pitch_rad);
  s.roll_rate_rad_s = (roll_next - s.roll_rad) / dt_s;
  s.pitch_rate_rad_s = (pitch_next - s.pitch_rad) / dt_s;
  s.roll_rad = roll_next;
  s.pitch_rad = pitch_next;
  s.yaw_rate_rad_s +=
      firstOrderGain(dt_s, c.yaw_rate_time_constant_s) * (yaw_rate_target - s.yaw_rate_rad_s);
  s.yaw_rad = wrapAngle(s.yaw_rad + s.yaw_rate_rad_s * dt_s);
  s.thrust_n += firstOrderGain(dt_s, c.thrust_time_constant_s) * (thrust_target - s.thrust_n);

  // Translation: m a = T R e_z - m g e_z - D (v - v_wind) + F_ext.
  const Eigen::Vector3d thrust_direction = orientation() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d air_velocity = s.velocity_mps - wind_mps;
  const Eigen::Vector3d drag(-c.linear_drag_xy_n_s_per_m * air_velocity.x(),
                             -c.linear_drag_xy_n_s_per_m * air_velocity.y(),
                             -c.linear_drag_z_n_s_per_m * air_velocity.z());
  Eigen::Vector3d force = s.thrust_n * thrust_direction + drag + external_force_n;
  force.z() -= c.mass_kg * c.gravity_mps2;

  if (s.on_ground && force.z() <= 0.0)
  {
    // The floor carries the weight and friction holds the legs.
    s.velocity_mps.setZero();
    s.acceleration_mps2.setZero();
    return;
  }
  s.on_ground = false;
  s.acceleration_mps2 = force / c.mass_kg;
  // Semi-implicit Euler: stable for the stiff-free dynamics here at >= 400 Hz.
  s.velocity_mps += s.acceleration_mps2 * dt_s;
  s.position_m += s.velocity_mps * dt_s;

  if (s.position_m.z() <= landedHeight())
  {
    // Touchdown: the landing gear absorbs the impact (no bounce).
    s.position_m.z() = landedHeight();
    s.velocity_mps.setZero();
    s.acceleration_mps2.setZero();
    s.roll_rad = s.pitch_rad = 0.0;
    s.roll_rate_rad_s = s.pitch_rate_rad_s = s.yaw_rate_rad_s = 0.0;
    s.on_ground = true;
  }
}

Eigen::Quaterniond QuadrotorModel::orientation() const
{
  return Eigen::AngleAxisd(state_.yaw_rad, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(state_.pitch_rad, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(state_.roll_rad, Eigen::Vector3d::UnitX());
}

Eigen::Vector3d QuadrotorModel::angularVelocityBody() const
{
  // Body rates from ZYX Euler-angle rates.
  const double sr = std::sin(state_.roll_rad);
  const double cr = std::cos(state_.roll_rad);
  const double sp = std::sin(state_.pitch_rad);
  const double cp = std::cos(state_.pitch_rad);
  const double dr = state_.roll_rate_rad_s;
  const double dp = state_.pitch_rate_rad_s;
  const double dy = state_.yaw_rate_rad_s;
  return Eigen::Vector3d(dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy);
}

Eigen::Vector3d QuadrotorModel::specificForceBody() const
{
  const Eigen::Vector3d specific_force_map =
      state_.acceleration_mps2 + config_.gravity_mps2 * Eigen::Vector3d::UnitZ();
  return orientation().conjugate() * specific_force_map;
}

double QuadrotorModel::hoverThrustPercent() const
{
  return 100.0 * config_.mass_kg * config_.gravity_mps2 / config_.max_thrust_n;
}

std::string validate(const QuadrotorModel::Config& c)
{
  ConfigCheck check;
  check.positive("mass_kg", c.mass_kg)
      .positive("gravity_mps2", c.gravity_mps2)
      .positive("max_thrust_n", c.max_thrust_n)
      .require(c.max_thrust_n > c.mass_kg * c.gravity_mps2,
               "max_thrust_n must exceed the weight mass_kg * gravity_mps2, or it cannot fly")
      .nonNegative("linear_drag_xy_n_s_per_m", c.linear_drag_xy_n_s_per_m)
      .nonNegative("linear_drag_z_n_s_per_m", c.linear_drag_z_n_s_per_m)
      .positive("attitude_time_constant_s", c.attitude_time_constant_s)
      .positive("yaw_rate_time_constant_s", c.yaw_rate_time_constant_s)
      .positive("thrust_time_constant_s", c.thrust_time_constant_s)
      .inRange("max_tilt_rad", c.max_tilt_rad, 1e-3, M_PI / 2 - 1e-3)
      .positive("max_yaw_rate_rad_s", c.max_yaw_rate_rad_s)
      .inRange("landed_base_height_m", c.landed_base_height_m, 0.0, 2.0);
  return check.error();
}

}  // namespace sim
}  // namespace surface_teleop
