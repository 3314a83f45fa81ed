#include "surface_teleop/sim/m100_autopilot.h"

#include "config_check.h"
#include "sim_math.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace surface_teleop
{
namespace sim
{
namespace
{
// Height error and climb rate under which the take-off counts as done (DJI reports
// IN_AIR_STANDBY then): settled, so that the climb-rate loop's integral holds the hover it found.
constexpr double kTakeoffToleranceM = 0.03;
constexpr double kTakeoffSettledSpeedMps = 0.03;
// The climb-rate integral runs only within this error (conditional anti-windup): a large error
// (a step of the climb-rate setpoint, a fall in THRUST mode) is the proportional term's job, and
// integrating it would overshoot; a bias leaves an error of bias / (m k_v), well inside.
constexpr double kIntegralBandMps = 0.5;
// Distance and speed under which the go-home task has arrived over home and lands.
constexpr double kHomeReachedM = 0.1;
constexpr double kHomeReachedSpeedMps = 0.05;

Ack ok(const std::string& message)
{
  return Ack{true, message, AckCode::kOk};
}
Ack refused(AckCode code, const std::string& message)
{
  return Ack{false, message, code};
}
}  // namespace

M100Autopilot::M100Autopilot(const Config& config, const QuadrotorModel::Config& vehicle)
  : config_(config), vehicle_(vehicle), pending_(config.command_latency_s)
{
}

void M100Autopilot::setHome(const Eigen::Vector3d& position_m)
{
  home_x_m_ = position_m.x();
  home_y_m_ = position_m.y();
  home_height_m_ = position_m.z();
}

Ack M100Autopilot::setControlAuthority(bool obtain)
{
  authority_ = obtain;
  if (!obtain)
  {
    // Releasing authority hands the vehicle back: queued setpoints die with it.
    pending_.clear();
    have_setpoint_ = false;
  }
  return ok(obtain ? "control authority obtained" : "control authority released");
}

Ack M100Autopilot::setArmed(bool arm, const QuadrotorModel::State& state)
{
  if (!state.on_ground)
    return refused(AckCode::kNotOnGround, "arming state can only change on the ground");
  if (phase_ != Phase::kIdle)
    return refused(AckCode::kTaskRunning, "a task is running");
  armed_ = arm;
  return ok(arm ? "motors armed" : "motors disarmed");
}

Ack M100Autopilot::startTask(Task task, const QuadrotorModel::State& state, double now_s)
{
  switch (task)
  {
    case Task::kTakeoff:
      if (!state.on_ground)
        return refused(AckCode::kNotOnGround, "take-off needs the vehicle on the ground");
      if (phase_ != Phase::kIdle)
        return refused(AckCode::kTaskRunning, "take-off refused: a task is running");
      setHome(state.position_m);
      armed_ = true;  // DJI's take-off starts the motors itself
      phase_ = Phase::kTakeoff;
      break;
    case Task::kLand:
      if (state.on_ground || phase_ == Phase::kLanding || phase_ == Phase::kFinishingLanding)
        return refused(AckCode::kNotInAir, "landing needs the vehicle in the air");
      phase_ = Phase::kLanding;
      break;
    case Task::kGoHome:
      if (state.on_ground || phase_ == Phase::kLanding || phase_ == Phase::kFinishingLanding)
        return refused(AckCode::kNotInAir, "go-home needs the vehicle in the air");
      phase_ = Phase::kGoHome;
      break;
    default:
      return refused(AckCode::kUnknownTask, "unknown task");
  }
  phase_start_s_ = now_s;
  pending_.clear();
  have_setpoint_ = false;
  return ok("task started");
}

SetpointResult M100Autopilot::submitSetpoint(const GenericSetpoint& setpoint, double now_s)
{
  if (!authority_)
    return {SetpointOutcome::kIgnoredNoAuthority, "no sdk_control_authority"};
  if (phase_ != Phase::kIdle)
    return {SetpointOutcome::kIgnoredTaskRunning, "a take-off, landing or go-home task runs"};
  if (!std::isfinite(setpoint.x) || !std::isfinite(setpoint.y) || !std::isfinite(setpoint.z) ||
      !std::isfinite(setpoint.yaw))
    return {SetpointOutcome::kRefused, "setpoint axes must be finite"};
  const FlagDecoding decoding =
      decodeSetpointFlag(setpoint.flag, config_.velocity_aiding_available);
  if (!decoding.supported)
    return {SetpointOutcome::kRefused, decoding.reason};
  pending_.push(now_s, ActiveSetpoint{setpoint, decoding.mode});
  SetpointResult result;
  result.clamped = describeClamp(setpoint, decoding.mode);
  clamped_count_ += !result.clamped.empty();
  return result;
}

std::string M100Autopilot::describeClamp(const GenericSetpoint& sp, const SetpointMode& mode) const
{
  // The limits runSetpoint() applies, said with the value that hit them.
  std::ostringstream out;
  const auto beyond = [&out](const char* what, double value, double limit, const char* unit)
  {
    if (std::abs(value) <= limit)
      return;
    out << (out.tellp() > 0 ? ", " : "") << what << " " << value << " " << unit << " clamped to +-"
        << limit;
  };
  if (mode.horizontal == HorizontalMode::kAngle)
  {
    beyond("roll", sp.x, vehicle_.max_tilt_rad, "rad");
    beyond("pitch", sp.y, vehicle_.max_tilt_rad, "rad");
  }
  else
    beyond("horizontal speed", std::hypot(sp.x, sp.y), config_.max_horizontal_speed_mps, "m/s");
  if (mode.vertical == VerticalMode::kThrust && (sp.z < 0.0 || sp.z > 100.0))
    out << (out.tellp() > 0 ? ", " : "") << "thrust " << sp.z << " % clamped to [0, 100]";
  else if (mode.vertical == VerticalMode::kVelocity)
    beyond("vertical speed", sp.z, config_.max_vertical_speed_mps, "m/s");
  if (mode.yaw == YawMode::kRate)
    beyond("yaw rate", sp.yaw, vehicle_.max_yaw_rate_rad_s, "rad/s");
  return out.str();
}

bool M100Autopilot::streamActive(double now_s) const
{
  return authority_ && have_setpoint_ && now_s - last_setpoint_time_s_ <= config_.stream_timeout_s;
}

AttitudeThrustCommand M100Autopilot::update(const QuadrotorModel::State& state, double now_s)
{
  step_s_ = last_update_s_ < 0.0 ? 0.0 : std::max(now_s - last_update_s_, 0.0);
  last_update_s_ = now_s;
  if (state.on_ground)
    vertical_integral_mps2_ = 0.0;  // the floor carried the weight: nothing to remember
  for (ActiveSetpoint& setpoint : pending_.popReady(now_s))
  {
    active_ = setpoint;
    have_setpoint_ = true;
    // The command takes effect now (after the latency); the timeout counts from here.
    last_setpoint_time_s_ = now_s;
  }

  AttitudeThrustCommand command;
  const double height = heightAboveTakeoff(state);
  switch (phase_)
  {
    case Phase::kTakeoff:
    {
      const double error = config_.takeoff_height_m - height;
      command = levelWithClimbRate(
          clamp(config_.height_gain_1_s * error, config_.takeoff_climb_rate_mps), state);
      if (std::abs(error) < kTakeoffToleranceM &&
          std::abs(state.velocity_mps.z()) < kTakeoffSettledSpeedMps && !state.on_ground)
      {
        phase_ = Phase::kIdle;
        hold_height_m_ = config_.takeoff_height_m;
        holding_height_ = true;
      }
      break;
    }
    case Phase::kGoHome:
    {
      // No GPS indoors: home is where the take-off started, known from the autopilot's own
      // dead reckoning (the sim uses the true position).
      const Eigen::Vector2d to_home(home_x_m_ - state.position_m.x(),
                                    home_y_m_ - state.position_m.y());
      const double speed = state.velocity_mps.head<2>().norm();
      if (to_home.norm() < kHomeReachedM && speed < kHomeReachedSpeedMps)
      {
        phase_ = Phase::kLanding;
        phase_start_s_ = now_s;
      }
      Eigen::Vector2d v_des = config_.horizontal_velocity_gain_1_s * to_home;
      if (v_des.norm() > config_.go_home_speed_mps)
        v_des *= config_.go_home_speed_mps / v_des.norm();
      command = trackVelocity(v_des, 0.0, state);
      break;
    }
    case Phase::kLanding:
      // With a velocity source the M100 brakes while it descends; without, it only levels.
      command =
          config_.velocity_aiding_available
              ? trackVelocity(Eigen::Vector2d::Zero(), -config_.landing_descent_rate_mps, state)
              : levelWithClimbRate(-config_.landing_descent_rate_mps, state);
      if (state.on_ground)
      {
        phase_ = Phase::kFinishingLanding;
        phase_start_s_ = now_s;
      }
      break;
    case Phase::kFinishingLanding:
      command.thrust_percent = config_.idle_thrust_percent;
      if (now_s - phase_start_s_ >= config_.finishing_landing_duration_s)
      {
        phase_ = Phase::kIdle;
        armed_ = false;
      }
      break;
    case Phase::kIdle:
      if (streamActive(now_s))
      {
        command = runSetpoint(active_, state);
        holding_height_ = false;
      }
      else if (!state.on_ground)
      {
        // Stopped stream: level and hold the height it had (the barometric altitude hold of
        // DJI's attitude mode); nobody holds the horizontal position.
        if (!holding_height_)
          hold_height_m_ = height;
        holding_height_ = true;
        command = levelWithClimbRate(clamp(config_.height_gain_1_s * (hold_height_m_ - height),
                                           config_.takeoff_climb_rate_mps),
                                     state);
      }
      else
      {
        command.thrust_percent = config_.idle_thrust_percent;
        holding_height_ = false;
      }
      break;
  }

  if (!armed_)
    command = AttitudeThrustCommand();

  switch (phase_)
  {
    case Phase::kTakeoff:
      status_ = FlightStatus::kTakeoff;
      break;
    case Phase::kLanding:
      status_ = FlightStatus::kLanding;
      break;
    case Phase::kFinishingLanding:
      status_ = FlightStatus::kFinishingLanding;
      break;
    case Phase::kGoHome:
      status_ = FlightStatus::kInAirStandby;
      break;
    case Phase::kIdle:
      status_ = state.on_ground ? FlightStatus::kOnGroundStandby : FlightStatus::kInAirStandby;
      break;
  }
  return command;
}

AttitudeThrustCommand M100Autopilot::runSetpoint(const ActiveSetpoint& setpoint,
                                                 const QuadrotorModel::State& state)
{
  const GenericSetpoint& sp = setpoint.values;
  const SetpointMode& mode = setpoint.mode;
  AttitudeThrustCommand command;

  // Yaw is always referenced to the ground frame (DJI YawLogic); angles are ENU here.
  command.yaw_rate_rad_s = mode.yaw == YawMode::kRate
                               ? sp.yaw
                               : config_.yaw_angle_gain_1_s * wrapAngle(sp.yaw - state.yaw_rad);
  command.yaw_rate_rad_s = clamp(command.yaw_rate_rad_s, vehicle_.max_yaw_rate_rad_s);

  if (mode.horizontal == HorizontalMode::kAngle)
  {
    if (mode.frame == HorizontalFrame::kBody)
    {
      command.roll_rad = sp.x;
      command.pitch_rad = sp.y;
    }
    else
    {
      // GROUND: x, y tilt the vehicle about the map x and y axes whatever its heading (the
      // body roll/pitch it would have at yaw 0). Rotate that thrust direction into the
      // yaw-aligned frame, where R e_z = (cos(roll) sin(pitch), -sin(roll), cos(roll) cos(pitch)).
      const Eigen::Vector3d ground_direction =
          Eigen::AngleAxisd(sp.y, Eigen::Vector3d::UnitY()) *
          (Eigen::AngleAxisd(sp.x, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ());
      const Eigen::Vector3d heading_direction =
          Eigen::AngleAxisd(-state.yaw_rad, Eigen::Vector3d::UnitZ()) * ground_direction;
      command.roll_rad = std::asin(std::min(std::max(-heading_direction.y(), -1.0), 1.0));
      command.pitch_rad = std::atan2(heading_direction.x(), heading_direction.z());
    }
  }
  else
  {
    Eigen::Vector2d v_des(sp.x, sp.y);
    if (mode.frame == HorizontalFrame::kBody)
      v_des = Eigen::Rotation2Dd(state.yaw_rad) * v_des;
    if (v_des.norm() > config_.max_horizontal_speed_mps)
      v_des *= config_.max_horizontal_speed_mps / v_des.norm();
    const Eigen::Vector2d accel = accelerationForVelocity(v_des, state);
    tiltForAcceleration(accel.x(), accel.y(), state.yaw_rad, &command.roll_rad, &command.pitch_rad);
  }
  command.roll_rad = clamp(command.roll_rad, vehicle_.max_tilt_rad);
  command.pitch_rad = clamp(command.pitch_rad, vehicle_.max_tilt_rad);

  switch (mode.vertical)
  {
    case VerticalMode::kThrust:
      command.thrust_percent = std::min(std::max(sp.z, 0.0), 100.0);
      break;
    case VerticalMode::kVelocity:
      command.thrust_percent = thrustForClimbRate(clamp(sp.z, config_.max_vertical_speed_mps),
                                                  state, command.roll_rad, command.pitch_rad);
      break;
    case VerticalMode::kPosition:
      command.thrust_percent =
          thrustForClimbRate(clamp(config_.height_gain_1_s * (sp.z - heightAboveTakeoff(state)),
                                   config_.max_vertical_speed_mps),
                             state, command.roll_rad, command.pitch_rad);
      break;
  }
  return command;
}

Eigen::Vector2d M100Autopilot::accelerationForVelocity(const Eigen::Vector2d& v_des_mps,
                                                       const QuadrotorModel::State& state) const
{
  // Proportional loop plus the drag the airframe feels at v_des, so that the velocity settles
  // on v_des rather than short of it.
  return config_.horizontal_velocity_gain_1_s * (v_des_mps - state.velocity_mps.head<2>()) +
         vehicle_.linear_drag_xy_n_s_per_m / vehicle_.mass_kg * v_des_mps;
}

AttitudeThrustCommand M100Autopilot::trackVelocity(const Eigen::Vector2d& v_des_mps, double vz_mps,
                                                   const QuadrotorModel::State& state)
{
  AttitudeThrustCommand command;
  const Eigen::Vector2d accel = accelerationForVelocity(v_des_mps, state);
  tiltForAcceleration(accel.x(), accel.y(), state.yaw_rad, &command.roll_rad, &command.pitch_rad);
  command.roll_rad = clamp(command.roll_rad, vehicle_.max_tilt_rad);
  command.pitch_rad = clamp(command.pitch_rad, vehicle_.max_tilt_rad);
  command.thrust_percent = thrustForClimbRate(vz_mps, state, command.roll_rad, command.pitch_rad);
  return command;
}

AttitudeThrustCommand M100Autopilot::levelWithClimbRate(double vz_mps,
                                                        const QuadrotorModel::State& state)
{
  AttitudeThrustCommand command;
  command.thrust_percent = thrustForClimbRate(vz_mps, state, 0.0, 0.0);
  return command;
}

double M100Autopilot::thrustForClimbRate(double vz_mps, const QuadrotorModel::State& state,
                                         double roll_rad, double pitch_rad)
{
  // Vertical acceleration a_z = k (vz_des - vz) + integral + drag at vz_des;
  // thrust T = m (g + a_z) / (cos(roll) cos(pitch)), then the command through the thrust curve.
  const double error = vz_mps - state.velocity_mps.z();
  if (!state.on_ground && std::abs(error) < kIntegralBandMps)
    vertical_integral_mps2_ = clamp(
        vertical_integral_mps2_ + config_.vertical_velocity_integral_gain_1_s2 * error * step_s_,
        config_.max_vertical_integral_mps2);
  const double az = config_.vertical_velocity_gain_1_s * error + vertical_integral_mps2_ +
                    vehicle_.linear_drag_z_n_s_per_m / vehicle_.mass_kg * vz_mps;
  const double tilt_cosine = std::max(std::cos(roll_rad) * std::cos(pitch_rad), 0.3);
  const double thrust_n =
      vehicle_.mass_kg * std::max(vehicle_.gravity_mps2 + az, 0.0) / tilt_cosine;
  return commandForThrustFraction(thrust_n / vehicle_.max_thrust_n,
                                  vehicle_.thrust_curve_quadratic_share);
}

void M100Autopilot::tiltForAcceleration(double ax_mps2, double ay_mps2, double yaw_rad,
                                        double* roll_rad, double* pitch_rad) const
{
  // Small-attitude inverse of a = g (R e_z)_xy in the yaw-aligned frame:
  // forward = g tan(pitch), left = -g tan(roll).
  const Eigen::Vector2d heading_accel =
      Eigen::Rotation2Dd(-yaw_rad) * Eigen::Vector2d(ax_mps2, ay_mps2);
  *pitch_rad = std::atan(heading_accel.x() / vehicle_.gravity_mps2);
  *roll_rad = std::atan(-heading_accel.y() / vehicle_.gravity_mps2);
}

std::string validate(const M100Autopilot::Config& c)
{
  ConfigCheck check;
  check.nonNegative("command_latency_s", c.command_latency_s)
      .positive("stream_timeout_s", c.stream_timeout_s)
      .positive("takeoff_height_m", c.takeoff_height_m)
      .positive("takeoff_climb_rate_mps", c.takeoff_climb_rate_mps)
      .positive("landing_descent_rate_mps", c.landing_descent_rate_mps)
      .nonNegative("finishing_landing_duration_s", c.finishing_landing_duration_s)
      .positive("go_home_speed_mps", c.go_home_speed_mps)
      .inRange("idle_thrust_percent", c.idle_thrust_percent, 0.0, 100.0)
      .positive("max_vertical_speed_mps", c.max_vertical_speed_mps)
      .positive("max_horizontal_speed_mps", c.max_horizontal_speed_mps)
      .positive("horizontal_velocity_gain_1_s", c.horizontal_velocity_gain_1_s)
      .positive("vertical_velocity_gain_1_s", c.vertical_velocity_gain_1_s)
      .nonNegative("vertical_velocity_integral_gain_1_s2", c.vertical_velocity_integral_gain_1_s2)
      .nonNegative("max_vertical_integral_mps2", c.max_vertical_integral_mps2)
      .positive("height_gain_1_s", c.height_gain_1_s)
      .positive("yaw_angle_gain_1_s", c.yaw_angle_gain_1_s);
  return check.error();
}

const char* toString(SetpointOutcome outcome)
{
  switch (outcome)
  {
    case SetpointOutcome::kAccepted:
      return "accepted";
    case SetpointOutcome::kIgnoredNoAuthority:
      return "ignored (no control authority)";
    case SetpointOutcome::kIgnoredTaskRunning:
      return "ignored (task running)";
    case SetpointOutcome::kRefused:
      return "refused";
  }
  return "unknown";
}

}  // namespace sim
}  // namespace surface_teleop
