#include "surface_teleop/control/failsafe_monitor.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace surface_teleop
{
namespace control
{
namespace
{
std::string fixed(double value, int digits)
{
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

void append(std::string* list, const std::string& item)
{
  if (!list->empty())
    *list += "; ";
  *list += item;
}

}  // namespace

std::string toString(LocalizationHealth health)
{
  switch (health)
  {
    case LocalizationHealth::kOk:
      return "OK";
    case LocalizationHealth::kDegraded:
      return "DEGRADED";
    case LocalizationHealth::kLost:
      return "LOST";
  }
  return "UNKNOWN";
}

std::string toString(FailsafeAction action)
{
  switch (action)
  {
    case FailsafeAction::kNone:
      return "NONE";
    case FailsafeAction::kWarn:
      return "WARN";
    case FailsafeAction::kHold:
      return "HOLD";
    case FailsafeAction::kLand:
      return "LAND";
  }
  return "UNKNOWN";
}

std::string validate(const FailsafeConfig& c)
{
  std::ostringstream out;
  if (!(c.link_lost_land_s > 0.0) || !(c.link_lost_land_s <= 600.0))
    out << "link_lost_land_s must be in (0, 600] s (got " << c.link_lost_land_s << ")";
  else if (!(c.odometry_lost_land_s > 0.0) || !(c.odometry_lost_land_s <= 60.0))
    out << "odometry_lost_land_s must be in (0, 60] s (got " << c.odometry_lost_land_s << ")";
  else if (!(c.battery_warn_percent >= 0.0) || !(c.battery_warn_percent <= 100.0))
    out << "battery_warn_percent must be in [0, 100] (got " << c.battery_warn_percent << ")";
  else if (!(c.battery_land_percent >= 0.0) || !(c.battery_land_percent < c.battery_warn_percent))
    out << "battery_land_percent must be in [0, battery_warn_percent) (got "
        << c.battery_land_percent << ")";
  return out.str();
}

FailsafeMonitor::FailsafeMonitor(const FailsafeConfig& config) : config_(config)
{
  const std::string reason = validate(config);
  if (!reason.empty())
    throw std::invalid_argument("invalid failsafe config: " + reason);
}

void FailsafeMonitor::onBattery(double percent)
{
  if (std::isfinite(percent))
    battery_percent_ = percent;
}

const FailsafeStatus& FailsafeMonitor::update(const FailsafeInputs& in)
{
  FailsafeStatus s;
  // The landing is latched while in the air; on the ground every trigger starts afresh.
  if (in.in_air)
  {
    s.land_reason = status_.land_reason;
    s.land_may_back_away = status_.land_may_back_away;
  }
  std::string land_now;
  bool land_blind = false;  // decided without a pose to back away on
  std::string hold, warn;
  double land_in = -1.0;
  const auto pending = [&land_in](double left_s)
  { land_in = land_in < 0.0 ? left_s : std::min(land_in, left_s); };

  // Operator link: only counted while the controller flies for the operator.
  s.link_lost = !in.link_ok;
  if (in.link_ok || !in.operator_flown)
    link_lost_since_s_ = -1.0;
  else
  {
    if (link_lost_since_s_ < 0.0)
      link_lost_since_s_ = in.now_s;
    const double lost_for = in.now_s - link_lost_since_s_;
    const std::string why = "operator link lost" +
                            (in.link_reason.empty() ? "" : " (" + in.link_reason + ")") + " for " +
                            fixed(lost_for, 1) + " s";
    if (lost_for >= config_.link_lost_land_s)
      land_now = why;
    else
    {
      append(&hold, why + ": holding on the surface, landing in " +
                        fixed(config_.link_lost_land_s - lost_for, 1) + " s");
      pending(config_.link_lost_land_s - lost_for);
    }
  }

  // Odometry and the estimator's health.
  s.odometry_lost = !in.odometry_ok || in.localization != LocalizationHealth::kOk;
  if (in.in_air && !in.odometry_ok)
  {
    const std::string why = "no odometry for " + fixed(in.odometry_age_s, 1) + " s";
    if (in.odometry_age_s >= config_.odometry_lost_land_s)
    {
      if (land_now.empty())
        land_now = why;
      land_blind = true;
    }
    else
    {
      append(&hold, why + ": attitude-level hold by the autopilot, landing in " +
                        fixed(config_.odometry_lost_land_s - in.odometry_age_s, 1) + " s");
      pending(config_.odometry_lost_land_s - in.odometry_age_s);
    }
  }
  if (in.in_air && in.localization != LocalizationHealth::kOk)
  {
    const std::string why =
        "localization " + toString(in.localization) +
        (in.localization_reason.empty() ? "" : " (" + in.localization_reason + ")");
    if (in.localization == LocalizationHealth::kLost)
    {
      if (land_now.empty())
        land_now = why;
      land_blind = true;
    }
    else
      append(&hold, why + ": holding on dead reckoning");
  }

  // Battery: warn, then land.
  s.battery_percent = battery_percent_;
  s.battery_low = battery_percent_ < config_.battery_warn_percent;
  s.battery_critical = battery_percent_ < config_.battery_land_percent;
  if (s.battery_critical && in.in_air)
  {
    if (land_now.empty())
      land_now = "battery " + fixed(battery_percent_, 1) + " % below " +
                 fixed(config_.battery_land_percent, 0) + " %";
  }
  else if (s.battery_critical)
    append(&warn, "battery " + fixed(battery_percent_, 1) + " %: take-off refused below " +
                      fixed(config_.battery_land_percent, 0) + " %");
  else if (s.battery_low)
    append(&warn, "battery " + fixed(battery_percent_, 1) + " % below " +
                      fixed(config_.battery_warn_percent, 0) + " %: land soon");

  if (in.in_air && s.land_reason.empty() && !land_now.empty())
  {
    s.land_reason = land_now;
    s.land_may_back_away = !land_blind;
  }
  if (!s.land_reason.empty())
  {
    s.action = FailsafeAction::kLand;
    s.reason = "landing: " + s.land_reason;
  }
  else if (!hold.empty())
  {
    s.action = FailsafeAction::kHold;
    s.land_in_s = land_in;
  }
  else if (!warn.empty())
    s.action = FailsafeAction::kWarn;
  if (!hold.empty())
    append(&s.reason, hold);
  if (!warn.empty())
    append(&s.reason, warn);
  status_ = s;
  return status_;
}

}  // namespace control
}  // namespace surface_teleop
