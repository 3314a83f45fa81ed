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
  // The rotors turn in proportion to the command and to the supply voltage.
  const double thrust_target = thrustAtCommand(command.thrust_percent) *
                               std::pow(supply_voltage_ratio_, c.thrust_voltage_exponent);

  // Second-order attitude loop per axis, x'' = w^2 (target - x) - 2 zeta w x', its rate
  // limited as the motors' differential thrust limits it (semi-implicit Euler: w dt < 0.05).
  const auto attitude_axis = [&](double target, double tau_s, double* angle, double* rate)
  {
    const double w = 2.0 * c.attitude_damping_ratio / tau_s;
    const double acceleration =
        w * w * (target - *angle) - 2.0 * c.attitude_damping_ratio * w * *rate;
    *rate = clamp(*rate + acceleration * dt_s, c.max_tilt_rate_rad_s);
    *angle += *rate * dt_s;
  };
  attitude_axis(roll_target, c.roll_time_constant_s, &s.roll_rad, &s.roll_rate_rad_s);
  attitude_axis(pitch_target, c.pitch_time_constant_s, &s.pitch_rad, &s.pitch_rate_rad_s);
  s.yaw_rate_rad_s +=
      firstOrderGain(dt_s, c.yaw_rate_time_constant_s) * (yaw_rate_target - s.yaw_rate_rad_s);
  s.yaw_rad = wrapAngle(s.yaw_rad + s.yaw_rate_rad_s * dt_s);
  s.thrust_n += firstOrderGain(dt_s, c.thrust_time_constant_s) * (thrust_target - s.thrust_n);

  // Translation: m a = T_ge R e_z - m g e_z - D_lin v_air - D_quad |v_air| v_air + F_ext.
  const Eigen::Vector3d thrust_direction = orientation() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d air_velocity = s.velocity_mps - wind_mps;
  const double horizontal_air_speed = air_velocity.head<2>().norm();
  const Eigen::Vector3d drag(
      -(c.linear_drag_xy_n_s_per_m + c.quadratic_drag_xy_n_s2_per_m2 * horizontal_air_speed) *
          air_velocity.x(),
      -(c.linear_drag_xy_n_s_per_m + c.quadratic_drag_xy_n_s2_per_m2 * horizontal_air_speed) *
          air_velocity.y(),
      -(c.linear_drag_z_n_s_per_m + c.quadratic_drag_z_n_s2_per_m2 * std::abs(air_velocity.z())) *
          air_velocity.z());
  Eigen::Vector3d force =
      groundEffectFactor() * s.thrust_n * thrust_direction + drag + external_force_n;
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

double QuadrotorModel::thrustAtCommand(double thrust_percent) const
{
  // Motor saturation: the ESCs cannot turn the rotors faster than at 100 %.
  const double u = std::min(std::max(thrust_percent, 0.0), 100.0) / 100.0;
  const double q = config_.thrust_curve_quadratic_share;
  return config_.max_thrust_n * ((1.0 - q) * u + q * u * u);
}

double QuadrotorModel::groundEffectFactor() const
{
  if (config_.ground_effect_rotor_radius_m <= 0.0)
    return 1.0;
  const double rotor_height =
      std::max(state_.position_m.z() - floor_height_m_, config_.landed_base_height_m) +
      config_.rotor_height_above_base_m;
  const double ratio = std::min(config_.ground_effect_rotor_radius_m / (4.0 * rotor_height), 0.5);
  return 1.0 / (1.0 - ratio * ratio);
}

double commandForThrustFraction(double thrust_fraction, double q)
{
  const double f = std::min(std::max(thrust_fraction, 0.0), 1.0);
  // q u^2 + (1 - q) u - f = 0, the positive root (written to stay exact as q -> 0).
  const double u =
      q < 1e-9 ? f : 2.0 * f / ((1.0 - q) + std::sqrt((1.0 - q) * (1.0 - q) + 4.0 * q * f));
  return 100.0 * u;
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
  return commandForThrustFraction(config_.mass_kg * config_.gravity_mps2 / config_.max_thrust_n,
                                  config_.thrust_curve_quadratic_share);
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
      .inRange("thrust_curve_quadratic_share", c.thrust_curve_quadratic_share, 0.0, 1.0)
      .inRange("thrust_voltage_exponent", c.thrust_voltage_exponent, 0.0, 3.0)
      .nonNegative("quadratic_drag_xy_n_s2_per_m2", c.quadratic_drag_xy_n_s2_per_m2)
      .nonNegative("quadratic_drag_z_n_s2_per_m2", c.quadratic_drag_z_n_s2_per_m2)
      .inRange("roll_time_constant_s", c.roll_time_constant_s, 0.02, 2.0)
      .inRange("pitch_time_constant_s", c.pitch_time_constant_s, 0.02, 2.0)
      .inRange("attitude_damping_ratio", c.attitude_damping_ratio, 0.3, 2.0)
      .positive("max_tilt_rate_rad_s", c.max_tilt_rate_rad_s)
      .positive("yaw_rate_time_constant_s", c.yaw_rate_time_constant_s)
      .positive("thrust_time_constant_s", c.thrust_time_constant_s)
      .inRange("max_tilt_rad", c.max_tilt_rad, 1e-3, M_PI / 2 - 1e-3)
      .positive("max_yaw_rate_rad_s", c.max_yaw_rate_rad_s)
      .inRange("landed_base_height_m", c.landed_base_height_m, 0.0, 2.0)
      .inRange("ground_effect_rotor_radius_m", c.ground_effect_rotor_radius_m, 0.0, 1.0)
      .inRange("rotor_height_above_base_m", c.rotor_height_above_base_m, 0.0, 1.0)
      .require(c.landed_base_height_m + c.rotor_height_above_base_m > 0.0 ||
                   c.ground_effect_rotor_radius_m == 0.0,
               "ground effect needs the rotors above the floor when landed: "
               "landed_base_height_m + rotor_height_above_base_m must be > 0");
  return check.error();
}

}  // namespace sim
}  // namespace surface_teleop
