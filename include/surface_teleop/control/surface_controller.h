// The surface-constrained controller of the paper's Section II with the mission around it:
// idle on the ground -> take-off (autopilot task) -> hold -> approach -> on-surface
// tele-operation <-> hold -> landing (autopilot task) -> idle.
//
// It never sees ROS: the node feeds it vehicle states, operator commands and autopilot flight
// status, performs the autopilot service calls it asks for, and sends its setpoints.
//
// One clock: update() runs on the odometry's stamps. Everything else the node passes is timed
// on the node's own clock when it arrived (`received_s`: commands, flight status, take-off,
// failsafe checks) and mapped onto the odometry's clock through the latest odometry's latency
// (received - stamp), so that a command's age and the guard's timeout are measured against
// the state they are applied to, whatever the localization's latency.
// Not thread-safe: call it from one thread (the node's callbacks are serialised).
#pragma once

#include "surface_teleop/control/command_guard.h"
#include "surface_teleop/control/disturbance_observer.h"
#include "surface_teleop/control/failsafe_monitor.h"
#include "surface_teleop/control/input_shaping.h"
#include "surface_teleop/control/state_feedback.h"
#include "surface_teleop/control/state_predictor.h"
#include "surface_teleop/control/surface.h"
#include "surface_teleop/control/velocity_filter.h"
#include "surface_teleop/control/yaw_controller.h"

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace control
{
enum class MissionState
{
  kIdle = 0,
  kTakingOff = 1,
  kHold = 2,
  kApproach = 3,
  kTeleop = 4,
  kLanding = 5
};

std::string toString(MissionState state);

// M100 flight status codes (/dji_sdk/flight_status).
enum class FlightStatus
{
  kUnknown = 0,
  kOnGroundStandby = 1,
  kTakeoff = 2,
  kInAirStandby = 3,
  kLanding = 4,
  kFinishingLanding = 5
};

// The landing's phases: the controller backs the MAV away from the surface along its normal,
// holds there until the autopilot accepts its landing task, then the autopilot descends.
enum class LandingPhase
{
  kNone = 0,      // not landing
  kBackAway = 1,  // flying away from the surface (setpoints sent)
  kHandover = 2,  // waiting for the autopilot's landing task (holding, or blind: no setpoint)
  kAutopilot = 3  // the autopilot's landing task runs (no setpoint)
};

std::string toString(LandingPhase phase);

struct MissionConfig
{
  double approach_speed_mps = 0.3;          // speed of the reference onto the surface
  double approach_deceleration_mps2 = 0.3;  // it speeds up and slows down at this rate
  // The profile's acceleration is fed forward this far ahead (about the vehicle's attitude
  // response plus the loop's latency), so that it stops on the surface rather than past it.
  double approach_lookahead_s = 0.3;
  double capture_distance_m = 0.05;      // approach ends when this close to the surface,
  double zero_input_hold_delay_s = 0.5;  // zero operator input for this long -> hold,
  double hold_capture_speed_mps = 0.1;   // once the MAV has slowed below this speed
  double takeoff_timeout_s = 30.0;       // autopilot take-off must end within this
  // Before the autopilot's (vertical) landing the MAV backs away along the surface's normal,
  // so that neither it nor its descent comes closer than this to the surface continued
  // downwards to the take-off height (a sloped plane's bottom edge would otherwise be passed
  // behind the slope). 0: the paper's vertical landing where the MAV is.
  double landing_clearance_m = 0.5;
  double landing_max_back_away_m = 3.0;  // the back-away is never longer than this
};

std::string validate(const MissionConfig& config);

struct ControllerConfig
{
  InputShapingConfig input;
  VelocityFilterConfig filter;
  StateFeedbackConfig feedback;
  YawControllerConfig yaw;
  CommandGuardConfig guard;
  MissionConfig mission;
  DisturbanceObserverConfig disturbance;
  FailsafeConfig failsafe;
  // No odometry for this long: the odometry is lost (no setpoint, the failsafe's timer runs).
  double odometry_timeout_s = 0.2;
  // Latency compensation (an extension): eq. (16) acts on the state predicted over the
  // localization and command latencies, not on the late measured one.
  StatePredictorConfig prediction;
  // Tunnel junction anticipation (an extension); the paper's sharp switch with radius 0 and
  // no hysteresis.
  SurfaceOptions anticipation{0.2, 0.1, 0.05};
};

// Checks every part; returns "" when valid, else "<part>.<field>: reason".
std::string validate(const ControllerConfig& config);

struct VehicleState
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // xi in map (m)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // v in map (m/s)
  double yaw_rad = 0.0;                                // psi_c (ENU)
  // base_link's z axis (the thrust's direction) in map, from the pose's orientation: the
  // disturbance observer's attitude aiding. NaN: unknown (the model-based observer alone).
  Eigen::Vector3d thrust_axis = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double stamp_s = 0.0;     // when it was true: the controller's clock
  double received_s = 0.0;  // when it arrived on the node's clock (0: unknown, = stamp_s)
};

struct ControlOutput
{
  MissionState state = MissionState::kIdle;
  bool send_setpoint = false;  // false while idle or while the autopilot flies a task
  AttitudeThrust attitude;     // roll, pitch, thrust to send
  double yaw_rate_cmd_radps = 0.0;
  Eigen::Vector3d xi_des = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_des = Eigen::Vector3d::Zero();
  Eigen::Vector3d u = Eigen::Vector3d::Zero();            // eq. (16), disturbance cancelled
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();  // estimated (m/s^2)
  Eigen::Vector2d v_operator = Eigen::Vector2d::Zero();   // after eq. (9)
  Eigen::Vector2d v_filtered = Eigen::Vector2d::Zero();   // after eqs. (10)-(14)
  std::vector<std::string> active_edges;
  int subplane = -1;
  bool on_surface = false;
  double distance_to_surface_m = 0.0;
  double yaw_des_rad = 0.0;
  bool link_ok = false;
  LocalizationHealth localization = LocalizationHealth::kOk;
  LandingPhase landing_phase = LandingPhase::kNone;
};

class SurfaceController
{
public:
  using TransitionCallback =
      std::function<void(MissionState from, MissionState to, const std::string& why)>;

  // The config must be valid (validate()); throws std::invalid_argument otherwise.
  explicit SurfaceController(const ControllerConfig& config = ControllerConfig());

  // Called on every state change, with the reason.
  void setTransitionCallback(TransitionCallback callback);

  // Replaces the surface. An invalid spec is refused with the reason; the surface in use is
  // kept. While on the surface, the MAV goes to hold and must be engaged onto the new one.
  bool setSurface(const SurfaceSpec& spec, std::string* reason);
  const SurfacePtr& surface() const
  {
    return surface_;
  }

  // Mission requests. Each returns false with the reason when not possible in this state.
  bool canTakeoff(std::string* reason) const;
  void takeoffStarted(double received_s);  // the autopilot accepted its take-off task
  bool requestEngage(std::string* reason);
  bool requestHold(std::string* reason);
  bool canLand(std::string* reason) const;
  // Starts the landing: backs away from the surface, then asks for the autopilot's task
  // (landingWanted()). False with the reason when not possible in this state.
  bool requestLanding(const std::string& why, std::string* reason);
  void landingStarted();  // the autopilot accepted its landing task

  void onFlightStatus(FlightStatus status, double received_s);

  // The localization's health. Not OK suspends tele-operation and the approach: the MAV holds
  // where it is (on the surface if it was on it), refuses take-off and engage, and picks up
  // where it was when the health is OK again (unless the operator asked for the hold).
  // LOST also asks for a landing (landingWanted()): the node calls the autopilot's task.
  void onLocalizationHealth(LocalizationHealth health, const std::string& reason);
  LocalizationHealth localizationHealth() const
  {
    return localization_;
  }
  const std::string& localizationReason() const
  {
    return localization_reason_;
  }
  // True when the autopilot's landing task should be called now: the back-away is done, or a
  // failsafe landed without a pose to back away on (odometry or localization lost).
  bool landingWanted() const;

  // Battery state of charge (percent, 0-100) for the battery failsafe.
  void onBattery(double percent);
  // The ground station's own view of its operator device (joystick, RC): lost counts as a
  // lost operator link, like commands that stop arriving.
  void onGroundStationLink(bool ok, const std::string& reason);
  // Evaluates the failsafes at `received_s` (the node's clock) without new odometry, so that a
  // lost odometry is noticed and acted on; update() does the same at every state.
  const FailsafeStatus& checkFailsafes(double received_s);
  const FailsafeStatus& failsafe() const
  {
    return failsafe_.status();
  }
  // The latency compensation: the latencies and the attitude response in use.
  const StatePredictor& predictor() const
  {
    return predictor_;
  }
  // A time of the node's clock on the controller's (odometry's) clock.
  double controlTime(double received_s) const
  {
    return received_s - clock_offset_s_;
  }

  // Operator command received at `received_s`; false with the reason when refused.
  bool onOperatorCommand(const OperatorCommand& command, double received_s, std::string* reason);

  // One control step at the state's time; `dt_s` is the time since the previous step.
  ControlOutput update(const VehicleState& state, double dt_s);

  MissionState state() const
  {
    return state_;
  }
  std::uint32_t rejectedCommands() const
  {
    return guard_.rejectedCount();
  }
  // The operator link's guard (its delay baseline also checks the stamps of mission actions).
  const CommandGuard& commandGuard() const
  {
    return guard_;
  }
  const ControllerConfig& config() const
  {
    return config_;
  }

private:
  void transition(MissionState to, const std::string& why);
  void enterHold(const Eigen::Vector3d& point, bool on_surface, const std::string& why);
  // The failsafe monitor's step at `now_s` (the controller's clock) and its actions.
  const FailsafeStatus& applyFailsafes(double now_s, bool odometry_ok, double odometry_age_s);
  void beginLanding(const std::string& why, bool back_away);
  // Moves approach_reference_ towards approach_target_ on the trapezoidal speed profile; sets
  // the reference velocity and the acceleration to feed forward. True once it is there.
  bool flyReference(double dt, ControlOutput* out, Eigen::Vector3d* a_ff);

  ControllerConfig config_;
  SurfacePtr surface_;
  CommandGuard guard_;
  FailsafeMonitor failsafe_;
  YawController yaw_;
  DisturbanceObserver disturbance_;
  Eigen::Vector2d operator_velocity_ = Eigen::Vector2d::Zero();   // slew-limited, (e2, e3)
  Eigen::Vector2d reference_velocity_ = Eigen::Vector2d::Zero();  // after the fence
  StatePredictor predictor_;
  Eigen::Vector3d commanded_acceleration_ = Eigen::Vector3d::Zero();
  TransitionCallback on_transition_;

  MissionState state_ = MissionState::kIdle;
  double takeoff_start_s_ = 0.0;
  double now_s_ = 0.0;
  double clock_offset_s_ = 0.0;  // received - stamp of the latest odometry
  double ground_z_m_ = 0.0;      // the take-off height (the landing's ground)
  bool has_state_ = false;
  VehicleState last_state_;

  // Hold
  Eigen::Vector3d hold_point_ = Eigen::Vector3d::Zero();
  bool hold_on_surface_ = false;
  bool hold_requested_ = false;        // an explicit hold is kept until the next engage
  bool pending_capture_hold_ = false;  // hold at the next state (after take-off)

  // Approach
  Eigen::Vector3d approach_reference_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_target_ = Eigen::Vector3d::Zero();
  double approach_speed_ = 0.0;  // of the reference, along the profile

  // Localization
  LocalizationHealth localization_ = LocalizationHealth::kOk;
  std::string localization_reason_;
  bool suspended_approach_ = false;  // the approach resumes when the localization is back
  bool odometry_hold_ = false;       // held for lost odometry: re-anchored when it is back

  // Landing
  LandingPhase landing_phase_ = LandingPhase::kNone;
  bool landing_blind_ = false;  // no pose: no setpoint until the autopilot lands it
  double back_away_deadline_s_ = 0.0;
  bool ground_link_ok_ = true;
  std::string ground_link_reason_;

  // Tele-operation
  double zero_input_since_s_ = -1.0;
  int subplane_ = -1;
};

}  // namespace control
}  // namespace surface_teleop
