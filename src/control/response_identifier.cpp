#include "surface_teleop/control/response_identifier.h"

#include "../sim/config_check.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>

namespace surface_teleop
{
namespace control
{
namespace
{
// The state predictor's integration step: the candidates are its model, discretised alike.
constexpr double kModelStepS = 0.0025;
// After a run starts, the candidates' states (started at the measured acceleration) need this
// long beyond the largest delay to forget their start before their errors count.
constexpr double kSettleS = 1.0;
// A gap between poses longer than this restarts the run (the candidates' states are stale).
constexpr double kMaxGapS = 0.5;

std::vector<double> grid(double lo, double hi, double step)
{
  std::vector<double> values;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-6));
  for (int i = 0; i <= n; ++i)
    values.push_back(lo + i * step);
  return values;
}
}  // namespace

std::string validate(const ResponseIdentifierConfig& c)
{
  sim::ConfigCheck check;
  check.inRange("window_s", c.window_s, 1.0, 600.0)
      .inRange("min_excitation_mps2", c.min_excitation_mps2, 0.0, 10.0)
      .inRange("min_time_s", c.min_time_s, 0.0, 600.0)
      .inRange("min_fit", c.min_fit, 0.0, 1.0)
      .inRange("min_time_constant_s", c.min_time_constant_s, 0.02, 1.0)
      .inRange("max_time_constant_s", c.max_time_constant_s, c.min_time_constant_s, 1.0)
      .inRange("time_constant_step_s", c.time_constant_step_s, 0.005, 1.0)
      .inRange("min_delay_s", c.min_delay_s, 0.0, 1.0)
      .inRange("max_delay_s", c.max_delay_s, c.min_delay_s, 1.0)
      .inRange("delay_step_s", c.delay_step_s, 0.0025, 1.0);
  if (!check.error().empty())
    return check.error();
  const std::size_t n =
      grid(c.min_time_constant_s, c.max_time_constant_s, c.time_constant_step_s).size() *
      grid(c.min_delay_s, c.max_delay_s, c.delay_step_s).size();
  check.require(n <= 4000, "the candidate grid has " + std::to_string(n) +
                               " models (at most 4000: widen time_constant_step_s or "
                               "delay_step_s)");
  return check.error();
}

ResponseIdentifier::ResponseIdentifier(const ResponseIdentifierConfig& config, double damping_ratio)
  : config_(config),
    time_constants_(
        grid(config.min_time_constant_s, config.max_time_constant_s, config.time_constant_step_s)),
    delays_(grid(config.min_delay_s, config.max_delay_s, config.delay_step_s)),
    candidates_(time_constants_.size() * delays_.size()),
    ax_(candidates_.size(), 0.0),
    ay_(candidates_.size(), 0.0),
    jx_(candidates_.size(), 0.0),
    jy_(candidates_.size(), 0.0)
{
  for (const double tau : time_constants_)
  {
    const double w = 2.0 * damping_ratio / tau;  // w_n = 2 zeta / tau, as the predictor's
    w2_.push_back(w * w);
    c2_.push_back(2.0 * damping_ratio * w);
  }
}

void ResponseIdentifier::pause()
{
  commands_.clear();
  running_ = false;
}

void ResponseIdentifier::startRun(double stamp_s, const Eigen::Vector2d& acceleration)
{
  run_start_s_ = stamp_s;
  run_input_ = acceleration;
  std::fill(ax_.begin(), ax_.end(), acceleration.x());
  std::fill(ay_.begin(), ay_.end(), acceleration.y());
  std::fill(jx_.begin(), jx_.end(), 0.0);
  std::fill(jy_.begin(), jy_.end(), 0.0);
  running_ = true;
}

void ResponseIdentifier::commanded(double stamp_s, const Eigen::Vector2d& acceleration)
{
  if (!config_.enabled || !acceleration.allFinite())
    return;
  while (!commands_.empty() && commands_.back().stamp_s >= stamp_s - 1e-9)
    commands_.pop_back();  // a repeated stamp replaces its own command
  commands_.push_back(Command{stamp_s, acceleration});
  // Bounded without measurements too (a pose without orientation feeds none): a gap longer
  // than kMaxGapS restarts the run, so no candidate needs older commands than these.
  const double oldest = stamp_s - delays_.back() - kMaxGapS;
  while (commands_.size() > 1 && commands_[1].stamp_s <= oldest)
  {
    run_input_ = commands_.front().acceleration;
    commands_.pop_front();
  }
}

Eigen::Vector2d ResponseIdentifier::inputAt(double t_s) const
{
  // The last command issued at or before t_s (the history is in stamp order).
  const auto after = std::upper_bound(commands_.begin(), commands_.end(), t_s + 1e-9,
                                      [](double t, const Command& c) { return t < c.stamp_s; });
  return after == commands_.begin() ? run_input_ : std::prev(after)->acceleration;
}

void ResponseIdentifier::measured(double stamp_s, const Eigen::Vector2d& acceleration)
{
  if (!config_.enabled || !acceleration.allFinite() || !std::isfinite(stamp_s))
    return;
  const double previous = stamp_s_;
  stamp_s_ = std::max(stamp_s_, stamp_s);
  if (commands_.empty())
  {
    running_ = false;
    return;
  }
  // A run is only running after a measurement, so `previous` is then a measurement's stamp.
  if (!running_ || stamp_s - previous > kMaxGapS)
  {
    startRun(stamp_s, acceleration);
    return;
  }
  const double dt = stamp_s - previous;
  if (dt <= 0.0)
    return;

  // The candidates' states, delay by delay (they share the input), in plain arrays so that the
  // loop over the time constants vectorises.
  const std::size_t n = time_constants_.size();
  const double* w2 = w2_.data();
  const double* c2 = c2_.data();
  for (std::size_t j = 0; j < delays_.size(); ++j)
  {
    double* ax = &ax_[j * n];
    double* ay = &ay_[j * n];
    double* jx = &jx_[j * n];
    double* jy = &jy_[j * n];
    for (double t = previous; t < stamp_s - 1e-9;)
    {
      const double h = std::min(kModelStepS, stamp_s - t);
      const Eigen::Vector2d input = inputAt(t - delays_[j]);
      const double ux = input.x();
      const double uy = input.y();
      for (std::size_t i = 0; i < n; ++i)
      {
        jx[i] += h * (w2[i] * (ux - ax[i]) - c2[i] * jx[i]);
        ax[i] += h * jx[i];
        jy[i] += h * (w2[i] * (uy - ay[i]) - c2[i] * jy[i]);
        ay[i] += h * jy[i];
      }
      t += h;
    }
  }

  if (stamp_s - run_start_s_ < delays_.back() + kSettleS)
    return;
  // Exponential window, uniform while it is shorter than window_s.
  learned_s_ += dt;
  const double alpha = dt / std::min(config_.window_s, learned_s_);
  const Eigen::Vector2d command = inputAt(stamp_s);
  command_mean_ += alpha * (command - command_mean_);
  command_mean_square_ += alpha * (command.cwiseAbs2() - command_mean_square_);
  measured_mean_ += alpha * (acceleration - measured_mean_);
  measured_mean_square_ += alpha * (acceleration.cwiseAbs2() - measured_mean_square_);
  for (std::size_t k = 0; k < candidates_.size(); ++k)
  {
    Candidate& c = candidates_[k];
    const Eigen::Vector2d e = acceleration - Eigen::Vector2d(ax_[k], ay_[k]);
    c.mean_error += alpha * (e - c.mean_error);
    c.mean_square_error += alpha * (e.cwiseAbs2() - c.mean_square_error);
  }
  selectBest();
}

void ResponseIdentifier::selectBest()
{
  for (int axis = 0; axis < 2; ++axis)
  {
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < candidates_.size(); ++k)
    {
      const Candidate& c = candidates_[k];
      const double cost = c.mean_square_error[axis] - c.mean_error[axis] * c.mean_error[axis];
      if (cost < best_cost)
      {
        best_cost = cost;
        best_[axis] = k;
      }
    }
    best_cost_[axis] = best_cost;
  }
}

double ResponseIdentifier::excitation() const
{
  return std::sqrt(std::max(0.0, (command_mean_square_ - command_mean_.cwiseAbs2()).sum()));
}

double ResponseIdentifier::fit(int axis) const
{
  const double variance = measured_mean_square_[axis] - measured_mean_[axis] * measured_mean_[axis];
  return variance > 1e-12 ? 1.0 - best_cost_[axis] / variance : 0.0;
}

bool ResponseIdentifier::ready() const
{
  return config_.enabled && learned_s_ >= config_.min_time_s &&
         excitation() >= config_.min_excitation_mps2 && fit(0) >= config_.min_fit &&
         fit(1) >= config_.min_fit;
}

double ResponseIdentifier::timeConstant(int axis) const
{
  return time_constants_[best_[axis] % time_constants_.size()];
}

double ResponseIdentifier::delay(int axis) const
{
  return delays_[best_[axis] / time_constants_.size()];
}

double ResponseIdentifier::meanTimeConstant() const
{
  return 0.5 * (timeConstant(0) + timeConstant(1));
}

double ResponseIdentifier::meanDelay() const
{
  return 0.5 * (delay(0) + delay(1));
}

}  // namespace control
}  // namespace surface_teleop
