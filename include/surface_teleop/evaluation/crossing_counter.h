// Counts the tunnel's plane transitions once each. The controller's active sub-plane may
// flicker between two planes while the MAV is at a junction (measurement noise on a tie); the
// paper's indicator is the number of crossings and the overshoot at each, so a change of
// sub-plane counts only once the new one has been held for `min_dwell_s`, and a flicker that
// falls back to the plane it left is no crossing at all.
//
// Not thread-safe: one instance per series, fed in time order.
#pragma once

#include <optional>
#include <vector>

namespace surface_teleop
{
namespace evaluation
{
struct Crossing
{
  double start_s = 0.0;      // first sample off the plane left, flickers included (junction)
  double confirmed_s = 0.0;  // when the new plane had been held for min_dwell_s
  int from = -1;
  int to = -1;
};

struct CrossingCounterConfig
{
  double min_dwell_s = 1.0;  // a new sub-plane held this long is a crossing
};

class CrossingCounter
{
public:
  using Config = CrossingCounterConfig;

  explicit CrossingCounter(const Config& config = Config());

  // One sample of the active sub-plane (negative: none, ignored). Returns the crossing it
  // confirms, if any.
  std::optional<Crossing> add(double t_s, int subplane);

  const std::vector<Crossing>& crossings() const
  {
    return crossings_;
  }

private:
  Config config_;
  int settled_ = -1;  // the plane last held for min_dwell_s (or the first one seen)
  int current_ = -1;  // the latest sample's plane
  double current_since_s_ = 0.0;
  double left_settled_s_ = 0.0;  // first sample off `settled_` since it was last held
  bool off_settled_ = false;
  std::vector<Crossing> crossings_;
};

// The whole series at once (t_s and subplane of the same length).
std::vector<Crossing> countCrossings(
    const std::vector<double>& t_s, const std::vector<int>& subplane,
    const CrossingCounter::Config& config = CrossingCounter::Config());

}  // namespace evaluation
}  // namespace surface_teleop
