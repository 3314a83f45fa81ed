// Online identification of the autopilot's horizontal response (an extension of the paper's
// controller). The state predictor and the disturbance observer model the autopilot as a delay
// then a second-order attitude response; a configured time constant and command latency that
// are not the vehicle's (a heavier payload, another firmware, a slower link) make the
// prediction wrong exactly when it matters, in a gust: over 60 drawn vehicles of the
// robustness bench, those with a 0.3-0.35 s response and 70-100 ms of latency made the
// flights beyond 10 cm, and the same flights with the drawn values in the model did not
// (doc/benchmarks.md, "Robustness").
//
// The identifier compares the acceleration of the measured attitude (the pose's thrust axis)
// with the response of a grid of candidate models (time constant x total delay) to the
// commands actually sent, and keeps the candidate whose error varies least over a sliding
// window, per axis (the error's mean is removed, so a constant attitude bias of the
// localization does not choose). Its answer is used once the window has seen enough
// commanded motion. Not thread-safe: one instance per control loop.
#pragma once

#include <Eigen/Core>

#include <deque>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace control
{
struct ResponseIdentifierConfig
{
  bool enabled = true;
  // Time constant of the exponential window the candidates' errors are averaged over.
  double window_s = 20.0;
  // The commanded horizontal acceleration's standard deviation over the window must reach
  // this before the answer is used (a hover with no wind says little about the response).
  double min_excitation_mps2 = 0.05;
  // Commanded flight the window must have seen before the answer is used.
  double min_time_s = 5.0;
  // Share of the measured acceleration's variance the best candidate must explain on each
  // axis (1 - its error's variance / the measurement's) before the answer is used: a pose
  // whose attitude does not follow the commands (an odometry source with a level or a fixed
  // orientation) teaches nothing.
  double min_fit = 0.5;
  // Candidate grid (inclusive ranges). The delay is the total one, from the stamp of the pose
  // a command was computed from to the autopilot acting on it: localization plus command
  // latency.
  double min_time_constant_s = 0.08;
  double max_time_constant_s = 0.60;
  double time_constant_step_s = 0.02;
  double min_delay_s = 0.0;
  double max_delay_s = 0.30;
  double delay_step_s = 0.01;
};

std::string validate(const ResponseIdentifierConfig& config);

class ResponseIdentifier
{
public:
  ResponseIdentifier(const ResponseIdentifierConfig& config, double damping_ratio);

  // The commands stop reaching the autopilot (a task flies it, or nobody does): the command
  // history is dropped, what was learnt is kept; the next command starts a new run.
  void pause();

  // The horizontal acceleration (map, m/s^2) commanded at the step of the pose stamped
  // `stamp_s`.
  void commanded(double stamp_s, const Eigen::Vector2d& acceleration);

  // The horizontal acceleration of the attitude measured at `stamp_s` (non-decreasing).
  void measured(double stamp_s, const Eigen::Vector2d& acceleration);

  // Whether the answer is to be used: enabled, min_time_s of commanded flight learnt, the
  // window's excitation above min_excitation_mps2 and the fit above min_fit on both axes.
  bool ready() const;
  // The best candidate of each axis (0: x, 1: y of the frame the accelerations are given in;
  // the autopilot's roll and pitch responses when that is the body's heading frame).
  double timeConstant(int axis) const;  // s
  double delay(int axis) const;         // s, the total delay
  // Their means over the two axes (s).
  double meanTimeConstant() const;
  double meanDelay() const;
  double learnedTime() const
  {
    return learned_s_;
  }
  double excitation() const;          // m/s^2, the commanded acceleration's standard deviation
  std::size_t commandHistory() const  // commands kept (bounded by the largest delay)
  {
    return commands_.size();
  }
  double fit(int axis) const;  // the share of the measurement's variance the best explains

private:
  struct Candidate
  {
    Eigen::Vector2d mean_error = Eigen::Vector2d::Zero();
    Eigen::Vector2d mean_square_error = Eigen::Vector2d::Zero();
  };
  struct Command
  {
    double stamp_s;
    Eigen::Vector2d acceleration;
  };

  Eigen::Vector2d inputAt(double t_s) const;
  void startRun(double stamp_s, const Eigen::Vector2d& acceleration);
  void selectBest();

  ResponseIdentifierConfig config_;
  std::vector<double> time_constants_;
  std::vector<double> delays_;
  std::vector<Candidate> candidates_;  // delay-major: [delay][time constant]
  // Each candidate's modelled acceleration and jerk per axis (same order), and each time
  // constant's w_n^2 and 2 zeta w_n.
  std::vector<double> ax_, ay_, jx_, jy_;
  std::vector<double> w2_, c2_;
  std::deque<Command> commands_;
  Eigen::Vector2d run_input_ = Eigen::Vector2d::Zero();  // before the run's first command
  double run_start_s_ = 0.0;
  bool running_ = false;  // commands since the last pause, candidates initialised
  double stamp_s_ = 0.0;  // the last measurement's
  double learned_s_ = 0.0;
  Eigen::Vector2d command_mean_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d command_mean_square_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d measured_mean_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d measured_mean_square_ = Eigen::Vector2d::Zero();
  double best_cost_[2] = {0.0, 0.0};
  std::size_t best_[2] = {0, 0};
};

}  // namespace control
}  // namespace surface_teleop
