// Guards the controller against the operator link: the link is never trusted (ARCHITECTURE
// section 6). Non-finite, out-of-range or out-of-order commands are refused and counted; the
// last good command is used for at most `timeout_s`, then the command is zero and disabled.
// Not thread-safe: one instance per control loop.
#pragma once

#include "surface_teleop/control/yaw_controller.h"

#include <cstdint>
#include <deque>
#include <map>
#include <sstream>
#include <string>

namespace surface_teleop
{
namespace control
{
enum class StickMapping
{
  kVerticalSurface = 0,
  kTunnel = 1
};

// One operator command, as carried by surface_teleop/TeleopCommand.
struct OperatorCommand
{
  std::uint32_t sequence = 0;
  double v2_mps = 0.0;  // along e2
  double v3_mps = 0.0;  // along e3
  double yaw_rate_radps = 0.0;
  int orientation_mode = static_cast<int>(OrientationMode::kAbsolute);
  int stick_mapping = static_cast<int>(StickMapping::kVerticalSurface);
  bool enable = false;
  double stamp_s = 0.0;  // the sender's time stamp (0: unknown, the delay is not checked)
  // Who sent it (the authenticated key id; 0 without authentication): each sender has its own
  // sequence and its own clock, so each has its own order check and delay baseline.
  std::uint32_t sender = 0;
};

struct CommandGuardConfig
{
  double timeout_s = 0.5;              // a command older than this is not used
  double reject_speed_mps = 5.0;       // |v| above this is garbage, not a fast operator
  double reject_yaw_rate_radps = 5.0;  // likewise for the yaw rate
  // A command that arrives this much later than the link's usual delay is stale: after a
  // network outage TCP delivers the whole backlog at once. The usual delay is a baseline of
  // (arrival - stamp), so the two clocks need not be synchronised. 0 disables the checks.
  double max_delay_s = 0.3;
  // A command stamped this much earlier than the baseline expects comes "from the future":
  // refused, so that one far-future stamp cannot move the baseline and lock the operator out.
  double max_future_s = 0.1;
  // A clock step of the sender (NTP, a restarted ground station) moves every delay at once:
  // after `clock_step_commands` consecutive refused commands whose delays agree within
  // `clock_step_spread_s` and whose arrivals span at least `clock_step_min_span_s`, the
  // baseline is moved to them. A backlog after an outage arrives in a burst with delays that
  // differ by the sender's period: it never qualifies.
  int clock_step_commands = 10;
  double clock_step_spread_s = 0.05;
  double clock_step_min_span_s = 0.15;
};

std::string validate(const CommandGuardConfig& config);

class CommandGuard
{
public:
  explicit CommandGuard(const CommandGuardConfig& config = CommandGuardConfig());

  // Takes a command received at `now_s`. Returns false and the reason when it is refused.
  bool accept(const OperatorCommand& command, double now_s, std::string* reason);

  // The command to apply at `now_s`: the last good one within the timeout, else zero velocity
  // with enable = false (orientation mode and mapping are kept).
  OperatorCommand current(double now_s) const;

  // A good command arrived within the timeout.
  bool linkOk(double now_s) const;

  std::uint32_t rejectedCount() const
  {
    return rejected_;
  }
  std::uint32_t staleCount() const
  {
    return stale_;
  }
  std::uint32_t futureCount() const
  {
    return future_;
  }

  // The stamp of another message of `sender` (a mission action) against that sender's
  // baseline: true when it has none yet, or when `stamp_s` is neither later than `max_late_s`
  // nor earlier than max_future_s. Does not move the baseline.
  bool stampPlausible(std::uint32_t sender, double stamp_s, double now_s, double max_late_s,
                      std::string* reason) const;

private:
  CommandGuardConfig config_;
  OperatorCommand last_;
  bool has_last_ = false;
  double last_time_s_ = 0.0;
  struct Outlier
  {
    double delay_s;
    double arrival_s;
  };
  struct Sender
  {
    bool has_sequence = false;
    std::uint32_t last_sequence = 0;
    // Baseline of (arrival - stamp): it follows the smallest delay of accepted commands and
    // may creep up slowly so that clock drift is followed; a clock step moves it (see Config).
    bool has_baseline = false;
    double baseline_s = 0.0;
    double baseline_time_s = 0.0;
    std::deque<Outlier> outliers;  // the consecutive refused commands since the last accepted
  };

  // Checks the stamp of a command that passed every other check; false and the reason when
  // it is stale or from the future.
  bool checkDelay(double stamp_s, double now_s, Sender* sender, std::ostringstream* why);

  std::uint32_t rejected_ = 0;
  std::uint32_t stale_ = 0;
  std::uint32_t future_ = 0;
  std::map<std::uint32_t, Sender> senders_;
};

}  // namespace control
}  // namespace surface_teleop
