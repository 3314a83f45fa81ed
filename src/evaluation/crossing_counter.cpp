#include "surface_teleop/evaluation/crossing_counter.h"

#include <stdexcept>

namespace surface_teleop
{
namespace evaluation
{
CrossingCounter::CrossingCounter(const Config& config) : config_(config)
{
  if (!(config.min_dwell_s >= 0.0))
    throw std::invalid_argument("min_dwell_s must be >= 0");
}

std::optional<Crossing> CrossingCounter::add(double t_s, int subplane)
{
  if (subplane < 0)
    return std::nullopt;
  if (settled_ < 0)
  {
    settled_ = current_ = subplane;
    current_since_s_ = t_s;
    return std::nullopt;
  }
  if (subplane != current_)
  {
    current_ = subplane;
    current_since_s_ = t_s;
  }
  if (current_ == settled_)
  {
    // Back for good: the next departure starts a new approach to the junction.
    if (t_s - current_since_s_ >= config_.min_dwell_s)
      off_settled_ = false;
    return std::nullopt;
  }
  if (!off_settled_)
  {
    off_settled_ = true;
    left_settled_s_ = t_s;
  }
  if (t_s - current_since_s_ < config_.min_dwell_s)
    return std::nullopt;
  Crossing c;
  c.start_s = left_settled_s_;
  c.confirmed_s = t_s;
  c.from = settled_;
  c.to = current_;
  crossings_.push_back(c);
  settled_ = current_;
  off_settled_ = false;
  return c;
}

std::vector<Crossing> countCrossings(const std::vector<double>& t_s,
                                     const std::vector<int>& subplane,
                                     const CrossingCounterConfig& config)
{
  if (t_s.size() != subplane.size())
    throw std::invalid_argument("countCrossings: times and sub-planes differ in length");
  CrossingCounter counter(config);
  for (size_t i = 0; i < t_s.size(); ++i)
    counter.add(t_s[i], subplane[i]);
  return counter.crossings();
}

}  // namespace evaluation
}  // namespace surface_teleop
