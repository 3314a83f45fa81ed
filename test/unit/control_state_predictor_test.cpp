// The state predictor (latency compensation): the autopilot model's latency and second-order
// response, the forward integration over the horizon, the heading of a spin, validation.
#include "surface_teleop/control/state_predictor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace surface_teleop
{
namespace control
{
namespace
{
constexpr double kStepS = 0.01;  // the controller's 100 Hz

// Runs the predictor as the controller does: advance to the stamp, then the command.
void run(StatePredictor* p, double* t_s, double duration_s, const Eigen::Vector3d& command)
{
  for (const double end = *t_s + duration_s; *t_s < end - 1e-9;)
  {
    *t_s += kStepS;
    p->advance(*t_s);
    p->commanded(command, 0.0);
  }
}
}  // namespace

TEST(StatePredictor, ValidatesItsParameters)
{
  EXPECT_EQ(validate(StatePredictorConfig()), "");
  StatePredictorConfig c;
  c.command_latency_s = -0.01;
  EXPECT_NE(validate(c).find("command_latency_s"), std::string::npos);
  c = StatePredictorConfig();
  c.attitude_time_constant_s = 0.0;
  EXPECT_NE(validate(c).find("attitude_time_constant_s"), std::string::npos);
  c = StatePredictorConfig();
  c.attitude_damping_ratio = std::nan("");
  EXPECT_NE(validate(c).find("attitude_damping_ratio"), std::string::npos);
}

TEST(StatePredictor, MeasuresTheLocalizationLatencyAsAMedianOfThePoses)
{
  StatePredictorConfig c;  // 50 ms until measured
  StatePredictor p(c);
  EXPECT_NEAR(p.localizationLatency(), 0.05, 1e-12);
  // The estimator's poses are 5 ms old; one hiccup of 0.3 s and bad clocks do not move it.
  for (int i = 0; i < 20; ++i)
    p.observeLatency(0.005);
  p.observeLatency(0.3);
  p.observeLatency(-1.0);
  p.observeLatency(std::nan(""));
  EXPECT_NEAR(p.localizationLatency(), 0.005, 1e-12);
  EXPECT_NEAR(p.horizon(), 0.005 + c.command_latency_s + c.lookahead_s, 1e-12);
  // A slower localization takes over within the window, clamped to the valid range.
  for (int i = 0; i < 50; ++i)
    p.observeLatency(2.0);
  EXPECT_NEAR(p.localizationLatency(), 0.5, 1e-12);

  c.measure_localization_latency = false;
  StatePredictor fixed(c);
  fixed.observeLatency(0.005);
  EXPECT_NEAR(fixed.localizationLatency(), 0.05, 1e-12);
}

TEST(StatePredictor, TheModelActsAfterBothLatenciesWithASecondOrderResponse)
{
  StatePredictorConfig c;  // 50 + 60 ms, tau 0.24 s, zeta 0.7
  StatePredictor p(c);
  double t = 0.0;
  p.advance(t);
  const Eigen::Vector3d step(1.0, 0.0, 1.0);
  p.commanded(step, 0.0);
  // Nothing before the autopilot acts on it (in measurement time: 110 ms after the stamp).
  run(&p, &t, 0.10, step);
  EXPECT_NEAR(p.appliedAcceleration().x(), 0.0, 1e-9);
  EXPECT_NEAR(p.appliedAcceleration().z(), 0.0, 1e-9);
  // The vertical (thrust) axis is first order at 50 ms: 63 % one time constant later.
  run(&p, &t, 0.06, step);
  EXPECT_NEAR(p.appliedAcceleration().z(), 1.0 - std::exp(-1.0), 0.05);
  // The horizontal axes overshoot by about 4.6 % (zeta 0.7) and settle.
  double peak = 0.0;
  for (int i = 0; i < 150; ++i)
  {
    run(&p, &t, kStepS, step);
    peak = std::max(peak, p.appliedAcceleration().x());
  }
  EXPECT_NEAR(peak, 1.046, 0.01);
  EXPECT_NEAR(p.appliedAcceleration().x(), 1.0, 0.01);
}

TEST(StatePredictor, PredictsOverTheHorizonWithTheModelAndTheDisturbance)
{
  StatePredictorConfig c;
  StatePredictor p(c);
  double t = 0.0;
  p.advance(t);
  const Eigen::Vector3d a(0.5, -0.2, 0.0);
  run(&p, &t, 3.0, a);  // settled: the model gives `a`
  const Eigen::Vector3d d(0.0, 0.1, 0.3);
  const Eigen::Vector3d x0(1.0, 2.0, 3.0), v0(0.4, 0.0, -0.1);
  Eigen::Vector3d x, v;
  p.predict(x0, v0, d, &x, &v);
  const double h = p.horizon();
  EXPECT_NEAR(h, 0.11, 1e-12);
  const Eigen::Vector3d total = a + d;
  EXPECT_LT((v - (v0 + h * total)).norm(), 1e-3);
  EXPECT_LT((x - (x0 + h * v0 + 0.5 * h * h * total)).norm(), 1e-4);

  // A command sent now is not seen over the horizon until the autopilot acts on it: a
  // reversal changes the prediction only through the model's response after the latencies.
  p.commanded(-a, 0.0);
  Eigen::Vector3d x_rev, v_rev;
  p.predict(x0, v0, d, &x_rev, &v_rev);
  EXPECT_LT((x_rev - x).norm(), 1e-9);
}

TEST(StatePredictor, TheHeadingAdvancesAtTheCommandedYawRate)
{
  StatePredictorConfig c;
  StatePredictor p(c);
  p.advance(0.0);
  p.commanded(Eigen::Vector3d::Zero(), 0.5);
  EXPECT_NEAR(p.predictYaw(1.0), 1.0 + 0.5 * (0.11 + 0.24), 1e-12);
  p.reset();
  EXPECT_NEAR(p.predictYaw(1.0), 1.0, 1e-12);
}

TEST(StatePredictor, DisabledItReturnsTheMeasuredState)
{
  StatePredictorConfig c;
  c.enabled = false;
  StatePredictor p(c);
  double t = 0.0;
  p.advance(t);
  run(&p, &t, 1.0, Eigen::Vector3d(1.0, 1.0, 1.0));
  p.commanded(Eigen::Vector3d(1.0, 1.0, 1.0), 0.5);
  Eigen::Vector3d x, v;
  p.predict(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d::Ones(), &x,
            &v);
  EXPECT_EQ(x, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(v, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(p.predictYaw(0.7), 0.7);
  EXPECT_EQ(p.horizon(), 0.0);
}

}  // namespace control
}  // namespace surface_teleop
