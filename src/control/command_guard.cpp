#include "surface_teleop/control/command_guard.h"

#include <algorithm>
#include <cmath>

namespace surface_teleop
{
namespace control
{
namespace
{
// A sequence number this far behind the last one is a restarted sender, not a late packet.
constexpr std::uint32_t kRestartGap = 1000;
// How fast the delay baseline may rise (s per s): it follows clock drift, not an outage.
constexpr double kDelayBaselineCreep = 0.01;
}  // namespace

std::string validate(const CommandGuardConfig& c)
{
  std::ostringstream out;
  if (!(c.timeout_s > 0.0) || !std::isfinite(c.timeout_s))
    out << "timeout_s must be positive (got " << c.timeout_s << ")";
  else if (!(c.reject_speed_mps > 0.0) || !std::isfinite(c.reject_speed_mps))
    out << "reject_speed_mps must be positive (got " << c.reject_speed_mps << ")";
  else if (!(c.reject_yaw_rate_radps > 0.0) || !std::isfinite(c.reject_yaw_rate_radps))
    out << "reject_yaw_rate_radps must be positive (got " << c.reject_yaw_rate_radps << ")";
  else if (!(c.max_delay_s >= 0.0) || !std::isfinite(c.max_delay_s))
    out << "max_delay_s must be >= 0 (got " << c.max_delay_s << ")";
  else if (!(c.max_future_s > 0.0) || !std::isfinite(c.max_future_s))
    out << "max_future_s must be positive (got " << c.max_future_s << ")";
  else if (c.clock_step_commands < 2 || c.clock_step_commands > 100)
    out << "clock_step_commands must be in [2, 100] (got " << c.clock_step_commands << ")";
  else if (!(c.clock_step_spread_s > 0.0) || !(c.clock_step_spread_s < c.max_delay_s))
    out << "clock_step_spread_s must be in (0, max_delay_s) (got " << c.clock_step_spread_s << ")";
  else if (!(c.clock_step_min_span_s >= 0.0) || !(c.clock_step_min_span_s <= 1.0))
    out << "clock_step_min_span_s must be in [0, 1] s (got " << c.clock_step_min_span_s << ")";
  return out.str();
}

CommandGuard::CommandGuard(const CommandGuardConfig& config) : config_(config) {}

bool CommandGuard::accept(const OperatorCommand& c, double now_s, std::string* reason)
{
  std::ostringstream why;
  if (!std::isfinite(c.v2_mps) || !std::isfinite(c.v3_mps) || !std::isfinite(c.yaw_rate_radps))
    why << "non-finite velocity or yaw rate";
  else if (std::abs(c.v2_mps) > config_.reject_speed_mps ||
           std::abs(c.v3_mps) > config_.reject_speed_mps)
    why << "tangential velocity (" << c.v2_mps << ", " << c.v3_mps << ") beyond "
        << config_.reject_speed_mps << " m/s";
  else if (std::abs(c.yaw_rate_radps) > config_.reject_yaw_rate_radps)
    why << "yaw rate " << c.yaw_rate_radps << " beyond " << config_.reject_yaw_rate_radps
        << " rad/s";
  else if (c.orientation_mode != static_cast<int>(OrientationMode::kAbsolute) &&
           c.orientation_mode != static_cast<int>(OrientationMode::kAutomatic))
    why << "unknown orientation mode " << c.orientation_mode;
  else if (c.stick_mapping != static_cast<int>(StickMapping::kVerticalSurface) &&
           c.stick_mapping != static_cast<int>(StickMapping::kTunnel))
    why << "unknown stick mapping " << c.stick_mapping;
  Sender& sender = senders_[c.sender];
  if (why.tellp() == 0 && sender.has_sequence && c.sequence != 0 &&
      c.sequence <= sender.last_sequence && sender.last_sequence - c.sequence < kRestartGap)
    why << "out-of-order sequence " << c.sequence << " (last " << sender.last_sequence << ")";
  if (why.tellp() == 0 && config_.max_delay_s > 0.0 && c.stamp_s > 0.0 && std::isfinite(c.stamp_s))
    checkDelay(c.stamp_s, now_s, &sender, &why);
  if (why.tellp() != 0)
  {
    ++rejected_;
    if (reason)
      *reason = why.str();
    return false;
  }
  sender.has_sequence = true;
  sender.last_sequence = c.sequence;
  last_ = c;
  has_last_ = true;
  last_time_s_ = now_s;
  return true;
}

bool CommandGuard::checkDelay(double stamp_s, double now_s, Sender* sender, std::ostringstream* why)
{
  Sender& s = *sender;
  const double delay = now_s - stamp_s;
  if (!s.has_baseline)
  {
    s.has_baseline = true;
    s.baseline_s = delay;
    s.baseline_time_s = now_s;
  }
  // The baseline may rise by the creep since its last update: drift, not an outage.
  const double allowed_rise = kDelayBaselineCreep * std::max(0.0, now_s - s.baseline_time_s);
  const double excess = delay - (s.baseline_s + allowed_rise);
  if (excess > config_.max_delay_s || excess < -config_.max_future_s)
  {
    s.outliers.push_back({delay, now_s});
    while (static_cast<int>(s.outliers.size()) > config_.clock_step_commands)
      s.outliers.pop_front();
    double lo = s.outliers.front().delay_s, hi = lo;
    for (const Outlier& o : s.outliers)
    {
      lo = std::min(lo, o.delay_s);
      hi = std::max(hi, o.delay_s);
    }
    const bool clock_step =
        static_cast<int>(s.outliers.size()) == config_.clock_step_commands &&
        hi - lo <= config_.clock_step_spread_s &&
        s.outliers.back().arrival_s - s.outliers.front().arrival_s >= config_.clock_step_min_span_s;
    if (!clock_step)
    {
      if (excess > 0.0)
      {
        ++stale_;
        *why << "stale command, " << excess << " s later than the link's usual delay";
      }
      else
      {
        ++future_;
        *why << "command from the future, stamped " << -excess
             << " s ahead of the link's usual delay";
      }
      return false;
    }
    // The sender's clock stepped: the baseline follows, from the smallest of the agreeing
    // delays (the one least delayed by the network).
    s.baseline_s = lo;
    s.baseline_time_s = now_s;
  }
  s.outliers.clear();
  s.baseline_s = std::min(delay, s.baseline_s + allowed_rise);
  s.baseline_time_s = now_s;
  return true;
}

bool CommandGuard::stampPlausible(std::uint32_t sender, double stamp_s, double now_s,
                                  double max_late_s, std::string* reason) const
{
  const auto it = senders_.find(sender);
  if (it == senders_.end() || !it->second.has_baseline || config_.max_delay_s <= 0.0)
    return true;
  const double excess = (now_s - stamp_s) - it->second.baseline_s;
  std::ostringstream why;
  if (!std::isfinite(stamp_s))
    why << "non-finite stamp";
  else if (excess > max_late_s)
    why << "stale, " << excess << " s later than the link's usual delay";
  else if (excess < -config_.max_future_s)
    why << "from the future, stamped " << -excess << " s ahead of the link's usual delay";
  if (why.tellp() == 0)
    return true;
  if (reason)
    *reason = why.str();
  return false;
}

bool CommandGuard::linkOk(double now_s) const
{
  return has_last_ && now_s - last_time_s_ <= config_.timeout_s;
}

OperatorCommand CommandGuard::current(double now_s) const
{
  if (linkOk(now_s))
    return last_;
  OperatorCommand stopped = last_;
  stopped.v2_mps = stopped.v3_mps = stopped.yaw_rate_radps = 0.0;
  stopped.enable = false;
  return stopped;
}

}  // namespace control
}  // namespace surface_teleop
