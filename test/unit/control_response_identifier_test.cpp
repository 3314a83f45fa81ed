// The autopilot response identification: a plant with per-axis time constants and a delay
// that differ from the controller's configuration, measured with noise and an attitude bias,
// is identified; too little flight or motion, or an attitude that does not follow the
// commands, is not used; a pause (a task flying the vehicle)
// does not teach it anything; the state predictor takes the answer; validation.
#include "surface_teleop/control/response_identifier.h"
#include "surface_teleop/control/state_predictor.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <deque>
#include <random>

namespace surface_teleop
{
namespace control
{
namespace
{
constexpr double kStepS = 0.01;  // the controller's 100 Hz

// A second-order response per axis (w_n = 2 zeta / tau) after a pure delay, integrated far
// finer than the identifier's model; the measurement adds white noise and a constant bias.
class Plant
{
public:
  Plant(double tau_x, double tau_y, double delay_s, unsigned seed)
    : tau_{tau_x, tau_y}, delay_s_(delay_s), rng_(seed)
  {
  }

  // The command computed at `t_s` acts from t_s + delay_s.
  void command(double t_s, const Eigen::Vector2d& a)
  {
    queue_.push_back({t_s + delay_s_, a});
  }

  // Advances to t_s and returns the measured acceleration.
  Eigen::Vector2d measure(double t_s, double noise, const Eigen::Vector2d& bias)
  {
    constexpr double h = 0.0002;
    for (; t_ < t_s - 1e-12; t_ += h)
    {
      while (!queue_.empty() && queue_.front().first <= t_ + 1e-12)
      {
        input_ = queue_.front().second;
        queue_.pop_front();
      }
      for (int i = 0; i < 2; ++i)
      {
        const double w = 2.0 * kZeta / tau_[i];
        jerk_[i] += h * (w * w * (input_[i] - acc_[i]) - 2.0 * kZeta * w * jerk_[i]);
        acc_[i] += h * jerk_[i];
      }
    }
    std::normal_distribution<double> n(0.0, noise);
    return acc_ + bias + Eigen::Vector2d(n(rng_), n(rng_));
  }

  static constexpr double kZeta = 0.7;

private:
  double tau_[2];
  double delay_s_;
  std::mt19937 rng_;
  std::deque<std::pair<double, Eigen::Vector2d>> queue_;
  Eigen::Vector2d input_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d acc_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d jerk_ = Eigen::Vector2d::Zero();
  double t_ = 0.0;
};

// Commands like a controller riding turbulence: low-passed noise, 0.3 m/s^2 RMS.
class Commands
{
public:
  explicit Commands(unsigned seed) : rng_(seed) {}
  Eigen::Vector2d next()
  {
    std::normal_distribution<double> n(0.0, 1.0);
    const double alpha = kStepS / 0.3;
    state_ += alpha * (Eigen::Vector2d(n(rng_), n(rng_)) * 1.3 - state_);
    return state_;
  }

private:
  std::mt19937 rng_;
  Eigen::Vector2d state_ = Eigen::Vector2d::Zero();
};

// Flies `duration_s` as the controller calls the identifier: measure, then command.
void fly(ResponseIdentifier* id, Plant* plant, Commands* commands, double* t_s, double duration_s,
         const Eigen::Vector2d& bias = Eigen::Vector2d::Zero(), double noise = 0.03)
{
  for (const double end = *t_s + duration_s; *t_s < end - 1e-9;)
  {
    *t_s += kStepS;
    id->measured(*t_s, plant->measure(*t_s, noise, bias));
    const Eigen::Vector2d a = commands->next();
    id->commanded(*t_s, a);
    plant->command(*t_s, a);
  }
}
}  // namespace

TEST(ResponseIdentifier, FindsEachAxisResponseAndTheDelayDespiteNoiseAndBias)
{
  // One degree of attitude bias (0.17 m/s^2) on both axes and 0.17 deg of noise: the ground-
  // truth stand-in's worst draw of the robustness bench.
  const Eigen::Vector2d bias(0.17, -0.17);
  for (const auto& truth :
       {std::array<double, 3>{0.33, 0.17, 0.12}, std::array<double, 3>{0.22, 0.26, 0.07},
        std::array<double, 3>{0.35, 0.35, 0.15}})
  {
    ResponseIdentifier id(ResponseIdentifierConfig(), Plant::kZeta);
    Plant plant(truth[0], truth[1], truth[2], 3);
    Commands commands(5);
    double t = 0.0;
    fly(&id, &plant, &commands, &t, 30.0, bias);
    ASSERT_TRUE(id.ready());
    for (int axis = 0; axis < 2; ++axis)
    {
      EXPECT_GT(id.fit(axis), 0.8) << "axis " << axis;
      EXPECT_NEAR(id.timeConstant(axis), truth[axis], 0.025) << "axis " << axis;
      EXPECT_NEAR(id.delay(axis), truth[2], 0.015) << "axis " << axis;
    }
  }
}

TEST(ResponseIdentifier, IsNotReadyWithoutEnoughFlightOrMotion)
{
  ResponseIdentifierConfig config;
  {
    ResponseIdentifier id(config, Plant::kZeta);
    Plant plant(0.3, 0.3, 0.1, 1);
    Commands commands(2);
    double t = 0.0;
    fly(&id, &plant, &commands, &t, 0.3 + 1.0 + config.min_time_s - 0.5);
    EXPECT_FALSE(id.ready()) << "learnt " << id.learnedTime() << " s";
    fly(&id, &plant, &commands, &t, 1.0);
    EXPECT_TRUE(id.ready()) << "learnt " << id.learnedTime() << " s";
  }
  {
    // A steady hover: the same command all along, nothing to learn from.
    ResponseIdentifier id(config, Plant::kZeta);
    Plant plant(0.3, 0.3, 0.1, 1);
    double t = 0.0;
    for (int k = 0; k < 3000; ++k)
    {
      t += kStepS;
      id.measured(t, plant.measure(t, 0.03, Eigen::Vector2d::Zero()));
      id.commanded(t, Eigen::Vector2d(0.1, 0.0));
      plant.command(t, Eigen::Vector2d(0.1, 0.0));
    }
    EXPECT_LT(id.excitation(), config.min_excitation_mps2);
    EXPECT_FALSE(id.ready());
  }
  {
    // An odometry whose attitude stays level while the vehicle is commanded about.
    ResponseIdentifier id(config, Plant::kZeta);
    Commands commands(3);
    std::mt19937 rng(4);
    std::normal_distribution<double> noise(0.0, 0.03);
    double t = 0.0;
    for (int k = 0; k < 3000; ++k)
    {
      t += kStepS;
      id.measured(t, Eigen::Vector2d(noise(rng), noise(rng)));
      id.commanded(t, commands.next());
    }
    EXPECT_GE(id.excitation(), config.min_excitation_mps2);
    EXPECT_LT(id.fit(0), config.min_fit);
    EXPECT_FALSE(id.ready());
  }
  config.enabled = false;
  ResponseIdentifier off(config, Plant::kZeta);
  Plant plant(0.3, 0.3, 0.1, 1);
  Commands commands(2);
  double t = 0.0;
  fly(&off, &plant, &commands, &t, 30.0);
  EXPECT_FALSE(off.ready());
  EXPECT_EQ(off.learnedTime(), 0.0);
}

TEST(ResponseIdentifier, LearnsNothingWhileCommandsDoNotReachTheAutopilot)
{
  ResponseIdentifier id(ResponseIdentifierConfig(), Plant::kZeta);
  Plant plant(0.30, 0.20, 0.10, 7);
  Commands commands(8);
  double t = 0.0;
  fly(&id, &plant, &commands, &t, 30.0);
  const double learnt = id.learnedTime();
  // A task flies the vehicle: its attitude swings on 1 m/s^2 that no command asked for.
  id.pause();
  for (int k = 0; k < 1000; ++k)
  {
    t += kStepS;
    id.measured(t, Eigen::Vector2d(std::sin(3.0 * t), std::cos(2.0 * t)));
  }
  EXPECT_EQ(id.learnedTime(), learnt);
  EXPECT_NEAR(id.timeConstant(0), 0.30, 0.025);
  EXPECT_NEAR(id.timeConstant(1), 0.20, 0.025);
}

TEST(ResponseIdentifier, KeepsABoundedHistoryWithoutMeasurements)
{
  // A pose without orientation: commands, no measured attitude, for an hour.
  ResponseIdentifier id(ResponseIdentifierConfig(), Plant::kZeta);
  for (int k = 1; k <= 360000; ++k)
    id.commanded(k * kStepS, Eigen::Vector2d(0.1, 0.0));
  // The largest delay (0.3 s) and the longest gap (0.5 s) at 100 Hz, and one more.
  EXPECT_LE(id.commandHistory(), 82u);
  EXPECT_FALSE(id.ready());
}

TEST(ResponseIdentifier, ThePredictorUsesTheAnswerOnceReady)
{
  StatePredictorConfig config;  // tau 0.24 s, command latency 60 ms
  config.localization_latency_s = 0.05;
  config.measure_localization_latency = false;
  StatePredictor predictor(config);
  Plant plant(0.34, 0.30, 0.05 + 0.09, 11);  // tau 0.32 on average, command latency 90 ms
  Commands commands(12);
  double t = 0.0;
  for (int k = 0; k < 3000; ++k)
  {
    t += kStepS;
    predictor.advance(t);
    // Measured in map with the vehicle heading 90 deg: the map's x is the body's -y.
    const Eigen::Vector2d body = plant.measure(t, 0.03, Eigen::Vector2d::Zero());
    predictor.measuredAcceleration(Eigen::Vector2d(-body.y(), body.x()), M_PI / 2);
    const Eigen::Vector2d a = commands.next();
    predictor.commanded(Eigen::Vector3d(-a.y(), a.x(), 0.0), 0.0, M_PI / 2);
    plant.command(t, a);
    if (k == 100)
    {
      EXPECT_EQ(predictor.attitudeTimeConstant(), 0.24);
      EXPECT_EQ(predictor.commandLatency(), 0.06);
    }
  }
  ASSERT_TRUE(predictor.identifier().ready());
  EXPECT_NEAR(predictor.attitudeTimeConstant(), 0.32, 0.025);
  EXPECT_NEAR(predictor.commandLatency(), 0.09, 0.015);
  EXPECT_NEAR(predictor.horizon(), 0.05 + 0.09, 0.015);
}

TEST(ResponseIdentifier, ValidatesItsParameters)
{
  EXPECT_EQ(validate(ResponseIdentifierConfig()), "");
  ResponseIdentifierConfig c;
  c.window_s = 0.0;
  EXPECT_NE(validate(c).find("window_s"), std::string::npos);
  c = ResponseIdentifierConfig();
  c.max_time_constant_s = 0.05;  // below the minimum
  EXPECT_NE(validate(c).find("max_time_constant_s"), std::string::npos);
  c = ResponseIdentifierConfig();
  c.min_fit = 1.5;
  EXPECT_NE(validate(c).find("min_fit"), std::string::npos);
  c = ResponseIdentifierConfig();
  c.delay_step_s = std::nan("");
  EXPECT_NE(validate(c).find("delay_step_s"), std::string::npos);
  c = ResponseIdentifierConfig();
  c.time_constant_step_s = 0.005;
  c.delay_step_s = 0.0025;
  EXPECT_NE(validate(c).find("candidate grid"), std::string::npos);
  StatePredictorConfig p;
  p.identification.min_time_s = -1.0;
  EXPECT_NE(validate(p).find("identification/min_time_s"), std::string::npos);
}

}  // namespace control
}  // namespace surface_teleop
