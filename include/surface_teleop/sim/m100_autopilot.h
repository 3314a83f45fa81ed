// The flight logic of a DJI M100 as seen through its SDK (dji_sdk ROS API, ARCHITECTURE.md
// section 5): control authority, arming, the take-off / landing / go-home tasks, the flight
// status codes, the command latency, the generic setpoint modes, and what happens when the
// setpoint stream stops. Its output is the attitude / thrust command of QuadrotorModel. It
// reads the true vehicle state, standing for the M100's own estimator. Not thread-safe.
#pragma once

#include "surface_teleop/sim/delay_line.h"
#include "surface_teleop/sim/quadrotor_model.h"
#include "surface_teleop/sim/setpoint_flag.h"

#include <cstdint>
#include <string>

namespace surface_teleop
{
namespace sim
{
// M100 values of /dji_sdk/flight_status.
enum class FlightStatus : std::uint8_t
{
  kOnGroundStandby = 1,
  kTakeoff = 2,
  kInAirStandby = 3,
  kLanding = 4,
  kFinishingLanding = 5
};

// dji_sdk DroneTaskControl task values for the M100.
enum class Task : std::uint8_t
{
  kGoHome = 1,
  kTakeoff = 4,
  kLand = 6
};

// The five axes of /dji_sdk/flight_control_setpoint_generic.
struct GenericSetpoint
{
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;
  std::uint8_t flag = 0;
};

enum class SetpointOutcome
{
  kAccepted,            // queued, runs after the command latency
  kIgnoredNoAuthority,  // sdk_control_authority not obtained
  kIgnoredTaskRunning,  // a take-off, landing or go-home task has the vehicle
  kRefused              // mode not supported or values not finite
};

struct SetpointResult
{
  SetpointOutcome outcome = SetpointOutcome::kAccepted;
  std::string reason;
  // Accepted, but beyond the M100's limits: what was clamped, with the value (empty if none).
  std::string clamped;
};

// Why the autopilot refused a request; m100_sim sends it as the response's ack_data (0 on
// success), so a refusal says its reason to a caller that sees only the DJI response.
enum class AckCode : std::uint32_t
{
  kOk = 0,
  kNotOnGround = 1,
  kTaskRunning = 2,
  kNotInAir = 3,
  kUnknownTask = 4,
  kAuthorityHeld = 5,
};

struct Ack
{
  bool result = false;
  std::string message;
  AckCode code = AckCode::kOk;
};

class M100Autopilot
{
public:
  struct Config
  {
    double command_latency_s = 0.02;
    // A stream silent for longer than this (about 4 commands at DJI's advised 50 Hz) counts
    // as stopped: the vehicle levels and holds the height it had, nobody holds its position.
    double stream_timeout_s = 0.08;
    double takeoff_height_m = 1.2;
    double takeoff_climb_rate_mps = 1.0;
    double landing_descent_rate_mps = 0.5;
    double finishing_landing_duration_s = 1.0;  // motors spin down after touchdown
    double go_home_speed_mps = 1.0;
    double idle_thrust_percent = 5.0;        // armed on the ground
    double max_vertical_speed_mps = 5.0;     // DJI VERTICAL_VELOCITY limit
    double max_horizontal_speed_mps = 30.0;  // DJI HORIZONTAL_VELOCITY limit
    // Gains of the autopilot's own outer loops, used by the non-ANGLE / non-THRUST modes.
    double horizontal_velocity_gain_1_s = 2.0;
    double vertical_velocity_gain_1_s = 4.0;
    // Integral action of the climb-rate loop (a PI, as any autopilot's): without it a vertical
    // force the model does not know (a payload, the battery's sag) leaves a climb-rate error,
    // and a take-off under a bias above about 0.5 N never reached its height tolerance.
    double vertical_velocity_integral_gain_1_s2 = 2.0;
    double max_vertical_integral_mps2 = 3.0;  // anti-windup clamp of the integral term
    double height_gain_1_s = 1.5;
    double yaw_angle_gain_1_s = 2.5;
    // Whether a velocity source (GPS, DJI Guidance) is assumed. A real M100 indoors has none
    // and cannot run HORIZONTAL_VELOCITY; the sim, when true, closes that loop on the true
    // velocity as an M100 with Guidance would, and when false refuses the mode.
    bool velocity_aiding_available = true;
  };

  M100Autopilot(const Config& config, const QuadrotorModel::Config& vehicle);

  // The take-off point: origin of height_above_takeoff and target of go-home.
  void setHome(const Eigen::Vector3d& position_m);

  // Services. Tasks do not need authority (DJI: take-off, landing, go-home are not gated).
  Ack setControlAuthority(bool obtain);
  Ack setArmed(bool arm, const QuadrotorModel::State& state);
  Ack startTask(Task task, const QuadrotorModel::State& state, double now_s);

  // A setpoint received at now_s; it takes effect command_latency_s later.
  SetpointResult submitSetpoint(const GenericSetpoint& setpoint, double now_s);

  // The command for the next physics step.
  AttitudeThrustCommand update(const QuadrotorModel::State& state, double now_s);

  FlightStatus flightStatus() const
  {
    return status_;
  }
  bool armed() const
  {
    return armed_;
  }
  bool hasAuthority() const
  {
    return authority_;
  }
  // Accepted setpoints that had a value beyond the M100's limits (clamped when flown).
  std::uint64_t clampedCount() const
  {
    return clamped_count_;
  }
  // True while setpoints are driving the vehicle (received recently, with authority).
  bool streamActive(double now_s) const;
  const Config& config() const
  {
    return config_;
  }

private:
  enum class Phase
  {
    kIdle,  // no task: setpoints or the stopped-stream behaviour
    kTakeoff,
    kGoHome,
    kLanding,
    kFinishingLanding
  };

  std::string describeClamp(const GenericSetpoint& setpoint, const SetpointMode& mode) const;

  struct ActiveSetpoint
  {
    GenericSetpoint values;
    SetpointMode mode;
  };

  AttitudeThrustCommand runSetpoint(const ActiveSetpoint& setpoint,
                                    const QuadrotorModel::State& state);
  // Horizontal acceleration (map) that brings the velocity to v_des_mps.
  Eigen::Vector2d accelerationForVelocity(const Eigen::Vector2d& v_des_mps,
                                          const QuadrotorModel::State& state) const;
  // Horizontal velocity (map) and vertical speed held, no yaw rate.
  AttitudeThrustCommand trackVelocity(const Eigen::Vector2d& v_des_mps, double vz_mps,
                                      const QuadrotorModel::State& state);
  // Level attitude, no yaw rate, vertical speed held at vz_mps.
  AttitudeThrustCommand levelWithClimbRate(double vz_mps, const QuadrotorModel::State& state);
  // PI climb-rate loop through the vehicle's thrust curve; advances the integral by step_s_.
  double thrustForClimbRate(double vz_mps, const QuadrotorModel::State& state, double roll_rad,
                            double pitch_rad);
  // Body roll/pitch that tilt the thrust towards a horizontal acceleration (map).
  void tiltForAcceleration(double ax_mps2, double ay_mps2, double yaw_rad, double* roll_rad,
                           double* pitch_rad) const;
  double heightAboveTakeoff(const QuadrotorModel::State& state) const
  {
    return state.position_m.z() - home_height_m_;
  }

  Config config_;
  QuadrotorModel::Config vehicle_;
  DelayLine<ActiveSetpoint> pending_;
  ActiveSetpoint active_;
  bool have_setpoint_ = false;
  double last_setpoint_time_s_ = -1e9;
  double last_update_s_ = -1.0;
  double step_s_ = 0.0;                  // since the previous update()
  double vertical_integral_mps2_ = 0.0;  // the climb-rate loop's integral term
  bool holding_height_ = false;          // stopped stream in the air: altitude hold
  double hold_height_m_ = 0.0;           // above take-off
  bool authority_ = false;
  std::uint64_t clamped_count_ = 0;
  bool armed_ = false;
  Phase phase_ = Phase::kIdle;
  double phase_start_s_ = 0.0;
  FlightStatus status_ = FlightStatus::kOnGroundStandby;
  double home_x_m_ = 0.0;
  double home_y_m_ = 0.0;
  double home_height_m_ = 0.0;
};

std::string validate(const M100Autopilot::Config& config);

const char* toString(SetpointOutcome outcome);

}  // namespace sim
}  // namespace surface_teleop
