// The disturbance observer alone, open loop: a vehicle whose attitude response is slower and
// later than the controller's model manoeuvres under a gust. The model-based observer lags the
// gust (and calls the model's error a disturbance); the attitude-aided one follows the gust and
// keeps the model-based one's steady state, even with a biased attitude through a spin.
#include "surface_teleop/control/disturbance_observer.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <deque>
#include <limits>

using namespace surface_teleop::control;
using Eigen::Vector3d;

namespace
{
constexpr double kDt = 0.01;  // odometry at 100 Hz

// A first-order response after a pure delay, per axis.
struct LaggedResponse
{
  double delay_s;
  double time_constant_s;
  std::deque<Vector3d> line;
  Vector3d output = Vector3d::Zero();
  Vector3d step(const Vector3d& input)
  {
    line.push_back(input);
    const std::size_t depth = static_cast<std::size_t>(std::lround(delay_s / kDt));
    const Vector3d delayed = line.size() > depth ? line.front() : Vector3d::Zero();
    if (line.size() > depth)
      line.pop_front();
    output += (kDt / time_constant_s) * (delayed - output);
    return output;
  }
};

// A 1-cosine gust of `peak` m/s^2 along x from 2 s to 4.5 s (the simulator's gust shape).
Vector3d gust(double t, double peak)
{
  const double phase = (t - 2.0) / 2.5;
  if (phase < 0.0 || phase > 1.0)
    return Vector3d::Zero();
  return Vector3d(0.5 * peak * (1.0 - std::cos(2.0 * M_PI * phase)), 0.0, 0.0);
}

struct ObserverRun
{
  double max_error_during_gust = 0.0;  // |estimate - d|, horizontal, m/s^2
  Vector3d final_error = Vector3d::Zero();
};

// Flies `seconds` of manoeuvres (a `command` m/s^2 sine at 2 rad/s on x, 1.3 rad/s on y) on a
// vehicle responding with 80 ms and 0.34 s while the model says 60 ms and 0.24 s; the measured
// attitude's acceleration is the true one plus `bias_mps2` fixed in the body's heading frame,
// the vehicle turning at `yaw_rate`. `aided` passes the measured attitude to the observer.
ObserverRun fly(bool aided, double command_mps2, double gust_peak, const Vector3d& constant_d,
                const Vector3d& bias_mps2, double yaw_rate, double seconds)
{
  DisturbanceObserverConfig config;
  DisturbanceObserver observer(config);
  LaggedResponse vehicle{0.08, 0.34, {}, Vector3d::Zero()};
  LaggedResponse model{0.06, 0.24, {}, Vector3d::Zero()};
  Vector3d v = Vector3d::Zero();
  ObserverRun run;
  for (double t = 0.0; t < seconds; t += kDt)
  {
    const Vector3d command(command_mps2 * std::sin(2.0 * t), command_mps2 * std::sin(1.3 * t), 0.0);
    const Vector3d applied_true = vehicle.step(command);
    const Vector3d applied_model = model.step(command);
    const Vector3d d = gust(t, gust_peak) + constant_d;
    v += kDt * (applied_true + d);
    const double yaw = yaw_rate * t;
    const Vector3d measured = applied_true + Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * bias_mps2;
    observer.updateWithApplied(v, applied_model, kDt, aided ? &measured : nullptr, yaw);
    EXPECT_EQ(observer.attitudeAided(), aided);
    const Vector3d error = observer.estimate() - d;
    if (t >= 2.0 && t <= 4.5)
      run.max_error_during_gust = std::max(run.max_error_during_gust, error.head<2>().norm());
    run.final_error = error;
  }
  return run;
}
}  // namespace

TEST(DisturbanceObserver, GivenTheMeasuredAttitudeThenAGustIsFollowedSeveralTimesCloser)
{
  // Hovering: a critically damped observer lags a ramp by 2 / bandwidth, 1 s at 2 rad/s for the
  // model-based one, 0.2 s at 10 rad/s for the aided one (0.35 and 0.11 m/s^2 on this gust).
  const ObserverRun model = fly(false, 0.0, 0.5, Vector3d::Zero(), Vector3d::Zero(), 0.0, 6.0);
  const ObserverRun aided = fly(true, 0.0, 0.5, Vector3d::Zero(), Vector3d::Zero(), 0.0, 6.0);
  EXPECT_GT(model.max_error_during_gust, 0.15);
  EXPECT_LT(aided.max_error_during_gust, 0.4 * model.max_error_during_gust);
  // Manoeuvring at 0.8 m/s^2 meanwhile: the model's 100 ms of timing error adds to both (on
  // the aided one only through the slow path), and the aided one is still much closer.
  const ObserverRun model_busy = fly(false, 0.8, 0.5, Vector3d::Zero(), Vector3d::Zero(), 0.0, 6.0);
  const ObserverRun aided_busy = fly(true, 0.8, 0.5, Vector3d::Zero(), Vector3d::Zero(), 0.0, 6.0);
  EXPECT_GT(model_busy.max_error_during_gust, 0.2);
  EXPECT_LT(aided_busy.max_error_during_gust, 0.5 * model_busy.max_error_during_gust);
}

TEST(DisturbanceObserver, GivenABiasedAttitudeThroughASpinThenNoSteadyError)
{
  // 1 deg of tilt bias (0.17 m/s^2), in a 0.5 rad/s spin, under a constant push.
  const Vector3d push(0.3, -0.2, 0.1);
  const Vector3d bias(0.17, -0.1, 0.0);
  const ObserverRun spinning = fly(true, 0.8, 0.0, push, bias, 0.5, 40.0);
  // What is left is the model-based observer's own response to the manoeuvres' model error.
  const ObserverRun reference = fly(false, 0.8, 0.0, push, Vector3d::Zero(), 0.0, 40.0);
  EXPECT_LT(spinning.final_error.head<2>().norm(), reference.final_error.head<2>().norm() + 0.03);
  EXPECT_LT(spinning.final_error.head<2>().norm(), 0.1);
  EXPECT_NEAR(spinning.final_error.z(), reference.final_error.z(), 1e-9);  // vertical: model
}

TEST(DisturbanceObserver, GivenNoOrANonFiniteAttitudeThenTheModelBasedObserverAlone)
{
  DisturbanceObserverConfig off;
  off.attitude_bandwidth_radps = 0.0;
  DisturbanceObserver aided{DisturbanceObserverConfig()}, plain(off);
  const Vector3d nan = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Vector3d v = Vector3d::Zero();
  for (int k = 0; k < 300; ++k)
  {
    const Vector3d applied(0.2 * std::sin(0.05 * k), 0.0, 0.0);
    v += kDt * (applied + Vector3d(0.1, 0.05, 0.0));
    aided.updateWithApplied(v, applied, kDt, k % 2 ? &nan : nullptr, 0.0);
    plain.updateWithApplied(v, applied, kDt, nullptr, 0.0);
    EXPECT_FALSE(aided.attitudeAided());
    EXPECT_TRUE(aided.estimate().allFinite());
    EXPECT_LT((aided.estimate() - plain.estimate()).norm(), 1e-12) << "step " << k;
  }
}

TEST(DisturbanceObserver, GivenTheAidedPathStartingThenTheEstimateDoesNotJump)
{
  DisturbanceObserver observer{DisturbanceObserverConfig()};
  Vector3d v = Vector3d::Zero();
  const Vector3d d(0.4, -0.3, 0.0);
  for (int k = 0; k < 500; ++k)
  {
    v += kDt * d;
    observer.updateWithApplied(v, Vector3d::Zero(), kDt, nullptr, 0.0);
  }
  const Vector3d before = observer.estimate();
  // The measured attitude arrives, 1 deg off: the estimate continues from the model-based one.
  const Vector3d measured(0.17, 0.0, 0.0);
  v += kDt * d;
  observer.updateWithApplied(v, Vector3d::Zero(), kDt, &measured, 0.3);
  EXPECT_TRUE(observer.attitudeAided());
  EXPECT_LT((observer.estimate() - before).norm(), 0.01);
}

TEST(DisturbanceObserver, ConfigValidationNamesTheAttitudeBandwidth)
{
  DisturbanceObserverConfig c;
  EXPECT_EQ(validate(c), "");
  c.attitude_bandwidth_radps = 0.0;
  EXPECT_EQ(validate(c), "");
  c.attitude_bandwidth_radps = 1.5;  // not faster than the model-based observer
  EXPECT_NE(validate(c).find("attitude_bandwidth_radps"), std::string::npos);
  c.attitude_bandwidth_radps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(validate(c).find("attitude_bandwidth_radps"), std::string::npos);
}
