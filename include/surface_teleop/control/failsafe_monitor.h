// Failsafes as PX4 and ArduPilot users expect them: one monitor owns the three triggers
// (operator link lost, odometry or estimator lost, battery low), the action each asks for and
// the reason, so that the controller applies one decision instead of scattered timers.
//
// Actions, from the least to the most severe: NONE, WARN (the operator is told), HOLD (the
// controller stops tele-operation: on the surface for a lost link, attitude-level on the
// autopilot's IMU without odometry) and LAND. A LAND is latched until the MAV is on the ground:
// a link or odometry that comes back after it does not cancel the landing.
//
// Every time is on the controller's clock (the odometry stamps, see SurfaceController).
// ROS-free; not thread-safe (one instance per controller).
#pragma once

#include <limits>
#include <string>

namespace surface_teleop
{
namespace control
{
// Health of the localization the controller flies on (the state estimator's ~status).
enum class LocalizationHealth
{
  kOk = 0,        // fused with visual odometry
  kDegraded = 1,  // dead reckoning: tele-operation is suspended, the MAV holds
  kLost = 2       // dead reckoning for too long: the MAV lands
};

std::string toString(LocalizationHealth health);

enum class FailsafeAction
{
  kNone = 0,
  kWarn = 1,
  kHold = 2,
  kLand = 3
};

std::string toString(FailsafeAction action);

struct FailsafeConfig
{
  // Operator link lost (no valid command within guard.timeout_s, or the ground station's
  // device link lost): hold on the surface, land after this.
  double link_lost_land_s = 30.0;
  // No odometry: the autopilot holds attitude-level on its IMU, land after this. (A state
  // estimator that reports LOST has waited its own lost_timeout_s already: it lands at once.)
  double odometry_lost_land_s = 3.0;
  // Battery state of charge (percent, 0-100): the operator is warned below the first, the MAV
  // lands below the second (DJI's M100 warns at about 30 % and lands at 10-15 %).
  double battery_warn_percent = 30.0;
  double battery_land_percent = 15.0;
};

// "" when valid, else "<field> ...: reason".
std::string validate(const FailsafeConfig& config);

// What the monitor is told at each step.
struct FailsafeInputs
{
  double now_s = 0.0;
  bool in_air = false;          // any mission state but IDLE
  bool operator_flown = false;  // HOLD, APPROACH or TELEOP: the operator's link is needed
  bool link_ok = true;          // the command guard's verdict and the ground station's link
  std::string link_reason;      // why it is not ok
  bool odometry_ok = true;      // odometry within the controller's odometry timeout
  double odometry_age_s = 0.0;
  LocalizationHealth localization = LocalizationHealth::kOk;
  std::string localization_reason;
};

struct FailsafeStatus
{
  FailsafeAction action = FailsafeAction::kNone;
  std::string reason;  // every active trigger, "; "-separated, the landing's first; "" if none
  bool link_lost = false;
  bool odometry_lost = false;  // no odometry, or the estimator DEGRADED or LOST
  bool battery_low = false;    // below battery_warn_percent
  bool battery_critical = false;
  double battery_percent = std::numeric_limits<double>::quiet_NaN();  // NaN: never heard
  // Time left before a pending landing (link or odometry timer); negative when none pending.
  double land_in_s = -1.0;
  // Why the latched landing was decided ("" when none).
  std::string land_reason;
  // Whether the landing may fly its back-away first: false when it was decided without a
  // trustworthy pose (odometry or localization lost).
  bool land_may_back_away = true;
};

class FailsafeMonitor
{
public:
  // The config must be valid (validate()); throws std::invalid_argument otherwise.
  explicit FailsafeMonitor(const FailsafeConfig& config = FailsafeConfig());

  // A battery reading (percent 0-100; a non-finite value is ignored, the last one is kept).
  void onBattery(double percent);

  // One step: evaluates the triggers at in.now_s and returns the decision.
  const FailsafeStatus& update(const FailsafeInputs& in);

  const FailsafeStatus& status() const
  {
    return status_;
  }
  const FailsafeConfig& config() const
  {
    return config_;
  }

private:
  FailsafeConfig config_;
  FailsafeStatus status_;
  double battery_percent_ = std::numeric_limits<double>::quiet_NaN();
  double link_lost_since_s_ = -1.0;  // negative: the link is ok
};

}  // namespace control
}  // namespace surface_teleop
