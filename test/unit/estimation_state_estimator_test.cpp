// The state estimator on a 70 s synthetic manoeuvring flight (circles, height oscillations,
// 2 m/s^2 accelerations, a full yaw turn) with the simulator's IMU, laser and barometer
// models and a VO at 20 Hz, 1.5 cm / 0.5 deg noise, 30-100 ms late.
#include "surface_teleop/estimation/state_estimator.h"
#include "surface_teleop/estimation/synthetic_flight.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

namespace se = surface_teleop::estimation;
using Type = se::SensorEvent::Type;

namespace
{
const se::SyntheticFlight& flight()
{
  static const se::SyntheticFlight flight{se::SyntheticFlight::Config{}};
  return flight;
}

const std::vector<se::SensorEvent>& nominalEvents()
{
  static const std::vector<se::SensorEvent> events =
      se::simulateSensors(flight(), se::SensorSimulationConfig{});
  return events;
}

std::vector<se::SensorEvent> withoutVo(std::vector<se::SensorEvent> events, double from_s,
                                       double to_s)
{
  events.erase(
      std::remove_if(events.begin(), events.end(),
                     [&](const se::SensorEvent& e)
                     { return e.type == Type::kVo && e.stamp_s >= from_s && e.stamp_s < to_s; }),
      events.end());
  return events;
}

void sortByArrival(std::vector<se::SensorEvent>* events)
{
  std::stable_sort(events->begin(), events->end(),
                   [](const se::SensorEvent& a, const se::SensorEvent& b)
                   {
                     if (a.arrival_s != b.arrival_s)
                       return a.arrival_s < b.arrival_s;
                     return static_cast<int>(a.type) < static_cast<int>(b.type);
                   });
}

// The estimate after every IMU sample, with the health and the truth.
struct Trace
{
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> position_m;
  std::vector<Eigen::Vector3d> position_error_m;
  std::vector<se::Health> health;
  se::FlightErrors errors;

  double maxPositionError(double from_s, double to_s) const
  {
    double max_error = 0.0;
    for (std::size_t i = 0; i < t_s.size(); ++i)
      if (t_s[i] >= from_s && t_s[i] < to_s)
        max_error = std::max(max_error, position_error_m[i].norm());
    return max_error;
  }
  double maxHeightError(double from_s, double to_s) const
  {
    double max_error = 0.0;
    for (std::size_t i = 0; i < t_s.size(); ++i)
      if (t_s[i] >= from_s && t_s[i] < to_s)
        max_error = std::max(max_error, std::abs(position_error_m[i].z()));
    return max_error;
  }
  // True when the health is `expected` at every sample of [from_s, to_s).
  bool healthIs(se::Health expected, double from_s, double to_s) const
  {
    for (std::size_t i = 0; i < t_s.size(); ++i)
      if (t_s[i] >= from_s && t_s[i] < to_s && health[i] != expected)
        return false;
    return true;
  }
};

Trace fly(const std::vector<se::SensorEvent>& events, se::StateEstimator* estimator,
          const std::function<void(double)>& at_imu = nullptr)
{
  Trace trace;
  trace.errors = se::runFlight(
      flight(), events, estimator, 5.0,
      [&](const se::SensorEvent& e, const se::TruthSample& truth)
      {
        if (at_imu)
          at_imu(e.stamp_s);
        trace.t_s.push_back(e.stamp_s);
        trace.position_m.push_back(estimator->state().position_m);
        trace.position_error_m.push_back(estimator->state().position_m - truth.position_m);
        trace.health.push_back(estimator->health(e.stamp_s));
      });
  return trace;
}

// A vehicle standing on the floor at (1, 2, 0) for duration_s.
se::SyntheticFlight::Config standingOnTheFloor(double duration_s)
{
  se::SyntheticFlight::Config config;
  config.manoeuvres = false;
  config.start_m = Eigen::Vector3d(1.0, 2.0, 0.0);
  config.duration_s = duration_s;
  return config;
}

const se::SensorEvent& lastOfType(const std::vector<se::SensorEvent>& events, Type type)
{
  return *std::find_if(events.rbegin(), events.rend(),
                       [type](const se::SensorEvent& e) { return e.type == type; });
}
}  // namespace

TEST(StateEstimator, GivenDelayedVoAndImuWhenFlyingTheManoeuvresThenTheStateTracksTheTruth)
{
  // Given the nominal sensors
  se::StateEstimator estimator(se::StateEstimator::Config{});
  // When flying the 70 s of manoeuvres
  const Trace trace = fly(nominalEvents(), &estimator);
  const se::FlightErrors& e = trace.errors;
  std::printf(
      "[ figures  ] position RMS %.2f cm (VO alone %.2f cm), max %.2f cm; velocity RMS "
      "%.2f cm/s\n",
      100 * e.position_rms_m, 100 * e.vo_position_rms_m, 100 * e.max_position_error_m,
      100 * e.velocity_rms_mps);
  // Then the estimate beats the 3 cm and 5 cm/s with a margin, and the VO it fuses
  EXPECT_LT(e.position_rms_m, 0.015);
  EXPECT_LT(e.position_rms_m, 0.5 * e.vo_position_rms_m);
  EXPECT_LT(e.max_position_error_m, 0.04);
  EXPECT_LT(e.velocity_rms_mps, 0.03);
  // and the health is OK from the first VO poses on, with almost no VO pose refused
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 0.5, 70.0));
  const se::EstimatorCounters& c = estimator.counters();
  EXPECT_GT(c.vo.accepted, 1350u);
  EXPECT_LE(c.vo.rejected(), 5u);
  EXPECT_EQ(c.vo_resets, 0u);
  // and the biases have converged from the IMU's turn-on errors (0.196 m/s^2, 0.0087 rad/s)
  const se::SensorEvent& imu = lastOfType(nominalEvents(), Type::kImu);
  const se::FilterState& s = estimator.state();
  const Eigen::Vector3d accel_bias_error = s.accel_bias_mps2 - imu.true_accel_bias_mps2;
  const Eigen::Vector3d gyro_bias_error = s.gyro_bias_rad_s - imu.true_gyro_bias_rad_s;
  std::printf(
      "[ figures  ] bias errors: accel %.4f %.4f %.4f m/s^2 (true %.3f %.3f %.3f), gyro "
      "%.5f %.5f %.5f rad/s\n",
      accel_bias_error.x(), accel_bias_error.y(), accel_bias_error.z(),
      imu.true_accel_bias_mps2.x(), imu.true_accel_bias_mps2.y(), imu.true_accel_bias_mps2.z(),
      gyro_bias_error.x(), gyro_bias_error.y(), gyro_bias_error.z());
  EXPECT_LT(accel_bias_error.cwiseAbs().maxCoeff(), 0.03);
  EXPECT_LT(gyro_bias_error.cwiseAbs().maxCoeff(), 0.001);
}

TEST(StateEstimator, GivenALateVoPoseWhenReplayedAtItsStampThenTheEstimateIsAsIfItCameOnTime)
{
  // Given the same VO poses on time, 60 ms late, and 60 ms late but taken as current (the
  // last 0.2 s of poses dropped, so that every late one has arrived at the end)
  se::SensorSimulationConfig sensors;
  sensors.vo_min_delay_s = sensors.vo_max_delay_s = 0.06;
  const double end_s = flight().config().duration_s;
  const std::vector<se::SensorEvent> late =
      withoutVo(se::simulateSensors(flight(), sensors), end_s - 0.2, end_s + 1.0);
  std::vector<se::SensorEvent> on_time = late;
  std::vector<se::SensorEvent> as_current = late;
  for (se::SensorEvent& e : on_time)
    e.arrival_s = e.stamp_s;
  sortByArrival(&on_time);
  for (se::SensorEvent& e : as_current)
    if (e.type == Type::kVo)
      e.vo.t_s = e.stamp_s = e.arrival_s;

  // When each feeds its own estimator
  se::StateEstimator on_time_estimator(se::StateEstimator::Config{});
  se::StateEstimator late_estimator(se::StateEstimator::Config{});
  se::StateEstimator as_current_estimator(se::StateEstimator::Config{});
  const Trace on_time_trace = fly(on_time, &on_time_estimator);
  const Trace late_trace = fly(late, &late_estimator);
  const Trace as_current_trace = fly(as_current, &as_current_estimator);

  // Then, once the late poses are in, the replayed estimate is the on-time one to round-off
  const se::FilterState& a = on_time_estimator.state();
  const se::FilterState& b = late_estimator.state();
  const double position_difference_m = (a.position_m - b.position_m).norm();
  const double covariance_difference = (a.covariance - b.covariance).cwiseAbs().maxCoeff();
  std::printf(
      "[ figures  ] final state on time vs late + replay: position %.1e m, covariance "
      "%.1e; position RMS: on time %.2f cm, late + replay %.2f cm, late as current "
      "%.2f cm\n",
      position_difference_m, covariance_difference, 100 * on_time_trace.errors.position_rms_m,
      100 * late_trace.errors.position_rms_m, 100 * as_current_trace.errors.position_rms_m);
  EXPECT_LT(position_difference_m, 1e-6);
  EXPECT_LT((a.velocity_mps - b.velocity_mps).norm(), 1e-6);
  EXPECT_LT(covariance_difference, 1e-9);
  EXPECT_EQ(late_estimator.counters().vo.accepted, on_time_estimator.counters().vo.accepted);
  // and along the flight the late estimate is nearly as good (it lacks the last 60 ms of VO)
  EXPECT_LT(late_trace.errors.position_rms_m, 1.2 * on_time_trace.errors.position_rms_m);
  // while taking the late poses as current is much worse
  EXPECT_GT(as_current_trace.errors.position_rms_m, 3.0 * late_trace.errors.position_rms_m);
}

TEST(StateEstimator, GivenAVoPoseOneMetreOffWhenGatedThenItIsRejectedCountedAndIgnored)
{
  // Given one VO pose at t = 30 s moved by 1 m
  std::vector<se::SensorEvent> events = nominalEvents();
  const auto outlier = std::find_if(events.begin(), events.end(),
                                    [](const se::SensorEvent& e)
                                    { return e.type == Type::kVo && e.stamp_s >= 30.0; });
  outlier->vo.position_m.x() += 1.0;
  const double outlier_stamp_s = outlier->stamp_s;
  // When fused, against the same flight without that pose
  se::StateEstimator without_estimator(se::StateEstimator::Config{});
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const Trace without =
      fly(withoutVo(nominalEvents(), outlier_stamp_s, outlier_stamp_s + 1e-6), &without_estimator);
  const Trace trace = fly(events, &estimator);
  // Then it is counted as rejected, and the estimate is exactly the one without it: no jump
  EXPECT_EQ(estimator.counters().vo.rejected_gate,
            without_estimator.counters().vo.rejected_gate + 1);
  double max_jump_m = 0.0;
  for (std::size_t i = 0; i < trace.t_s.size(); ++i)
    max_jump_m = std::max(max_jump_m, (trace.position_m[i] - without.position_m[i]).norm());
  EXPECT_LT(max_jump_m, 1e-9);
  EXPECT_LT(trace.maxPositionError(29.5, 31.0), 0.03);
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 29.5, 31.0));
}

TEST(StateEstimator, GivenAVoThatTakesAClimbForNothingWhenItFollowsTheReanchorRequestThenNoReset)
{
  // Given a VO that misses 0.25 m of climb from t = 35 s (far points only: the climb is taken
  // for a pitch), and re-anchors on the estimate 0.1 s after the estimator asks it to
  std::vector<se::SensorEvent> events = nominalEvents();
  const auto vo_error = [](double t_s) { return -0.5 * std::clamp(t_s - 35.0, 0.0, 0.5); };
  for (se::SensorEvent& e : events)
    if (e.type == Type::kVo)
      e.vo.position_m.z() += vo_error(e.vo.t_s);
  se::StateEstimator::Config config;
  se::StateEstimator estimator(config);
  double requested_at_s = -1.0;
  // When flying on
  const Trace trace =
      fly(events, &estimator,
          [&](double t_s)
          {
            if (requested_at_s >= 0.0 || estimator.counters().vo_reanchor_requests == 0)
              return;
            requested_at_s = t_s;
            // The poses of the images taken after the re-anchoring are right.
            for (se::SensorEvent& e : events)
              if (e.type == Type::kVo && e.vo.t_s > t_s + 0.1)
                e.vo.position_m.z() -= vo_error(e.vo.t_s);
          });
  // Then the estimator asked once and never took the VO's wrong height
  const se::EstimatorCounters& c = estimator.counters();
  std::printf(
      "[ figures  ] VO missing a 0.25 m climb: re-anchor asked at %.2f s, max error %.2f cm\n",
      requested_at_s, 100 * trace.maxPositionError(34.0, 70.0));
  EXPECT_EQ(c.vo_reanchor_requests, 1u);
  EXPECT_EQ(c.vo_resets, 0u);
  EXPECT_GT(requested_at_s, 35.0);
  EXPECT_LT(requested_at_s, 36.5);
  EXPECT_LT(trace.maxPositionError(34.0, 70.0), 0.05);
  // and the re-anchored VO is fused again
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, requested_at_s + 0.5, 70.0));
}

TEST(StateEstimator, GivenAVoWrongOnlyInHeightThenItsHorizontalPositionIsStillFused)
{
  // Given a VO that drops 10 cm behind in z for 2 s from t = 35 s (the plane mission's take-off
  // in front of the mezzanine's stripes), right in x and y, the laser right
  std::vector<se::SensorEvent> events = nominalEvents();
  for (se::SensorEvent& e : events)
    if (e.type == Type::kVo && e.vo.t_s >= 35.0 && e.vo.t_s < 37.0)
      e.vo.position_m.z() -= 0.10;
  const auto horizontalError = [](const Trace& trace, double from_s, double to_s)
  {
    double max_error = 0.0;
    for (std::size_t i = 0; i < trace.t_s.size(); ++i)
      if (trace.t_s[i] >= from_s && trace.t_s[i] < to_s)
        max_error = std::max(max_error, trace.position_error_m[i].head<2>().norm());
    return max_error;
  };
  // When flying with vo_fuse_without_height, and without
  se::StateEstimator::Config config;
  se::StateEstimator with(config);
  const Trace fused = fly(events, &with);
  config.vo_fuse_without_height = false;
  se::StateEstimator without(config);
  const Trace refused = fly(events, &without);
  std::printf(
      "[ figures  ] VO 10 cm low for 2 s: max horizontal error %.2f cm fused without its "
      "height (%u poses), %.2f cm refused whole (%u refused, %u re-anchor requests)\n",
      100 * horizontalError(fused, 34.0, 40.0), with.counters().vo_fused_without_height,
      100 * horizontalError(refused, 34.0, 40.0), without.counters().vo.rejected_gate,
      without.counters().vo_reanchor_requests);
  // Then the poses are fused without their z, the estimate stays OK and within 2 cm across,
  // and the height within 3 cm (the laser's)
  EXPECT_GT(with.counters().vo_fused_without_height, 10u);
  EXPECT_LT(horizontalError(fused, 34.0, 40.0), 0.02);
  EXPECT_LT(fused.maxHeightError(34.0, 40.0), 0.03);
  EXPECT_TRUE(fused.healthIs(se::Health::kOk, 34.0, 40.0));
  // where refusing them whole leaves the estimate to the IMU (DEGRADED)
  EXPECT_FALSE(refused.healthIs(se::Health::kOk, 34.0, 40.0));
}

TEST(StateEstimator, GivenAVoReAnchoredFarAwayWhenItIgnoresTheReanchorRequestThenThePoseIsResetToIt)
{
  // Given a VO whose map frame jumps by (1, -0.5, 0) m at t = 35 s (it re-anchored)
  const Eigen::Vector3d shift(1.0, -0.5, 0.0);
  std::vector<se::SensorEvent> events = nominalEvents();
  for (se::SensorEvent& e : events)
    if (e.type == Type::kVo && e.stamp_s >= 35.0)
      e.vo.position_m += shift;
  // When flying on
  se::StateEstimator::Config config;
  se::StateEstimator estimator(config);
  const Trace trace = fly(events, &estimator);
  // Then after vo_reset_after_rejections refused poses the VO is asked to re-anchor, after as
  // many more the estimate is reset to the VO's, once, and tracks it again: the filter is not
  // locked out
  const se::EstimatorCounters& c = estimator.counters();
  const unsigned run = static_cast<unsigned>(config.vo_reset_after_rejections);
  EXPECT_EQ(c.vo_reanchor_requests, 1u);
  EXPECT_EQ(c.vo_resets, 1u);
  EXPECT_GE(c.vo.rejected_gate, 2 * run);
  EXPECT_LE(c.vo.rejected_gate, 2 * run + 5);
  double max_error_after_m = 0.0;
  for (std::size_t i = 0; i < trace.t_s.size(); ++i)
    if (trace.t_s[i] > 37.0)
      max_error_after_m = std::max(max_error_after_m, (trace.position_error_m[i] - shift).norm());
  EXPECT_LT(max_error_after_m, 0.04);
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 37.0, 70.0));
}

TEST(StateEstimator, GivenAVoOffsetInHeightAgainstTheLaserThenItIsDownWeightedNotResetOverAndOver)
{
  // Given a VO whose z is 0.148 m low all along (anchored on the floor, not on base_link)
  std::vector<se::SensorEvent> events = nominalEvents();
  for (se::SensorEvent& e : events)
    if (e.type == Type::kVo)
      e.vo.position_m.z() -= 0.148;
  // When flying
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const Trace trace = fly(events, &estimator);
  // Then after a reset or two the inflated VO noise lets both sensors in: the laser holds z,
  // the VO the rest, and the health stays OK
  const long ok = std::count(trace.health.begin(), trace.health.end(), se::Health::kOk);
  std::printf(
      "[ figures  ] VO 0.148 m low: position RMS %.2f cm, max z error %.2f cm, %u "
      "resets, VO noise inflation %.0f, OK %.1f %% of the time\n",
      100 * trace.errors.position_rms_m, 100 * trace.maxHeightError(5.0, 70.0),
      estimator.counters().vo_resets, estimator.voNoiseInflation(),
      100.0 * ok / trace.health.size());
  EXPECT_LE(estimator.counters().vo_resets, 2u);
  EXPECT_LT(trace.errors.position_rms_m, 0.03);
  EXPECT_LT(trace.errors.velocity_rms_mps, 0.05);
  EXPECT_LT(trace.maxHeightError(5.0, 70.0), 0.03);
  EXPECT_GT(ok, static_cast<long>(0.95 * trace.health.size()));
}

TEST(StateEstimator, GivenAVoDriftingAcrossAFacadeWhenFixedAgainstItThenTheEstimateStaysRight)
{
  // Given a VO that drifts 12 cm along x over the flight (a facade's normal), and 5 Hz fixes
  // of x against the facade (1 cm noise) that say nothing about y and z
  std::vector<se::SensorEvent> events = nominalEvents();
  const auto drift_at = [](double t_s) { return 0.12 * std::max(0.0, t_s - 5.0) / 65.0; };
  for (se::SensorEvent& e : events)
    if (e.type == Type::kVo)
      e.vo.position_m.x() += drift_at(e.stamp_s);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  const auto fly_with_fixes = [&](bool fixes, se::StateEstimator* estimator)
  {
    double next_fix_s = 5.0;
    return fly(events, estimator,
               [&](double t_s)
               {
                 if (!fixes || t_s < next_fix_s)
                   return;
                 next_fix_s += 0.2;
                 se::PositionFix fix;
                 fix.t_s = t_s - 0.05;  // a cloud's age
                 fix.position_m = flight().at(fix.t_s).position_m;
                 fix.position_m.x() += noise(rng);
                 fix.position_m.y() += 3.0;  // unobserved: must not pull
                 fix.covariance = Eigen::Vector3d(0.01 * 0.01, 1e4, 1e4).asDiagonal();
                 estimator->addPositionFix(fix);
               });
  };
  se::StateEstimator with(se::StateEstimator::Config{});
  const Trace fixed = fly_with_fixes(true, &with);
  se::StateEstimator without(se::StateEstimator::Config{});
  const Trace drifting = fly_with_fixes(false, &without);
  const auto max_x_error = [](const Trace& t, double from_s)
  {
    double e = 0.0;
    for (std::size_t i = 0; i < t.t_s.size(); ++i)
      if (t.t_s[i] >= from_s)
        e = std::max(e, std::abs(t.position_error_m[i].x()));
    return e;
  };
  std::printf(
      "[ figures  ] VO drifting 12 cm along x: max x error %.2f cm with fixes (VO drift "
      "estimated %.1f cm of %.1f), %.2f cm without; y error max %.2f cm\n",
      100 * max_x_error(fixed, 20.0), 100 * with.state().vo_drift_m.x(), 100 * drift_at(70.0),
      100 * max_x_error(drifting, 20.0), 100 * fixed.maxPositionError(20.0, 70.0));
  // Then the fixes hold x, the drift is the VO's, and the unobserved directions are untouched
  EXPECT_EQ(with.counters().position_fix.rejected(), 0u);
  EXPECT_GT(with.counters().position_fix.accepted, 300u);
  EXPECT_LT(max_x_error(fixed, 20.0), 0.025);
  EXPECT_NEAR(with.state().vo_drift_m.x(), drift_at(70.0), 0.02);
  EXPECT_LT(fixed.maxPositionError(20.0, 70.0), 0.04);
  EXPECT_GT(max_x_error(drifting, 20.0), 0.09);  // the same flight without them: the VO's drift
  EXPECT_TRUE(fixed.healthIs(se::Health::kOk, 10.0, 70.0));
}

TEST(StateEstimator, GivenAOneSecondVoDropoutWhenDeadReckoningThenDegradedAndWithinFiveCentimetres)
{
  // Given no VO image in [30, 31) s
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const Trace trace = fly(withoutVo(nominalEvents(), 30.0, 31.0), &estimator);
  // Then the health is DEGRADED from vo_timeout_s after the last image on (29.954 s)
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 29.0, 30.25));
  EXPECT_TRUE(trace.healthIs(se::Health::kDegraded, 30.26, 31.03));
  // and dead reckoning on the IMU and the heights stays within 5 cm
  const double max_error_m = trace.maxPositionError(30.0, 31.1);
  std::printf("[ figures  ] 1 s VO dropout: max position error %.2f cm\n", 100 * max_error_m);
  EXPECT_LT(max_error_m, 0.05);
  // and it is OK again as soon as the first late image after the gap is fused
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 31.11, 70.0));
  EXPECT_EQ(estimator.counters().vo_resets, 0u);
}

TEST(StateEstimator, GivenALongVoDropoutThenLostAfterTheTimeoutAndOkWhenTheVoIsBack)
{
  // Given no VO image in [30, 34) s
  se::StateEstimator::Config config;
  se::StateEstimator estimator(config);
  const Trace trace = fly(withoutVo(nominalEvents(), 30.0, 34.0), &estimator);
  // Then DEGRADED, LOST lost_timeout_s after the last image (29.954 s), OK when the VO is back
  EXPECT_TRUE(trace.healthIs(se::Health::kDegraded, 30.26, 32.95));
  EXPECT_TRUE(trace.healthIs(se::Health::kLost, 32.96, 34.03));
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 34.11, 70.0));
  // and the gate takes the VO back without a reset: the covariance grew with the drift
  EXPECT_EQ(estimator.counters().vo_resets, 0u);
  std::printf("[ figures  ] 4 s VO dropout: max position error %.2f cm\n",
              100 * trace.maxPositionError(30.0, 34.2));
  EXPECT_LT(trace.maxPositionError(34.5, 70.0), 0.03);
}

TEST(StateEstimator, GivenNoVoPoseYetThenDegradedFromTheFirstImuSampleAndOkOnceItCame)
{
  // Given a VO whose first image comes 2 s after the IMU's first sample (a camera that starts
  // late)
  se::StateEstimator estimator(se::StateEstimator::Config{});
  std::string first_reason;
  const Trace trace = fly(withoutVo(nominalEvents(), 0.0, 2.0), &estimator,
                          [&](double t_s)
                          {
                            if (first_reason.empty())
                              first_reason = estimator.healthReason(t_s);
                          });
  ASSERT_FALSE(trace.t_s.empty());
  // Then the health is not OK before it, not even in the first vo_timeout_s (the controller
  // would let the MAV take off on the IMU alone), and OK once its poses are fused
  EXPECT_TRUE(trace.healthIs(se::Health::kDegraded, trace.t_s.front(), 1.95));
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 2.2, 70.0));
  EXPECT_NE(first_reason.find("no VO pose yet"), std::string::npos) << first_reason;
}

TEST(StateEstimator, GivenOneLostVoFrameThenStillOkButAVoSilentForTheTimeoutDegrades)
{
  // Given a LOST report at t = 30 s, the poses going on (one bad frame)
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const Trace trace = fly(nominalEvents(), &estimator,
                          [&estimator](double t_s)
                          {
                            if (std::abs(t_s - 30.0) < 1e-9)
                              estimator.reportVoState(t_s, true);
                          });
  // Then the IMU bridges it: OK throughout
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 29.0, 70.0));

  // and given LOST frames and no pose from 30 s to 31 s, DEGRADED from vo_timeout_s on
  se::StateEstimator silent(se::StateEstimator::Config{});
  const Trace dropout = fly(withoutVo(nominalEvents(), 30.0, 31.0), &silent,
                            [&silent](double t_s)
                            {
                              if (t_s >= 30.0 && t_s < 31.0)
                                silent.reportVoState(t_s, true);
                            });
  EXPECT_TRUE(dropout.healthIs(se::Health::kOk, 29.0, 30.2));
  EXPECT_TRUE(dropout.healthIs(se::Health::kDegraded, 30.45, 31.0));
  EXPECT_TRUE(dropout.healthIs(se::Health::kOk, 31.3, 70.0));
}

TEST(StateEstimator, GivenAVoLosingItsTrackEveryHalfSecondThenDegradedThenLostAndOkWhenItStops)
{
  // Given a VO that reports LOST for one frame every 0.5 s from 35 s to 45 s, tracking (and its
  // poses fused) in between: the tunnel mission's VO over the wagon's bland paint, re-anchored
  // 19 times in 4 s while the estimate went 0.6 m off across the wagon
  const auto lose_every_half_second = [](se::StateEstimator* estimator, double t_s)
  {
    const double k = (t_s - 35.0) / 0.5;
    if (t_s >= 35.0 && t_s < 45.0 && std::abs(k - std::round(k)) < 1e-6)
      estimator->reportVoState(t_s, true);
  };
  se::StateEstimator::Config config;
  se::StateEstimator estimator(config);
  std::string reason_at_38;
  const Trace trace = fly(nominalEvents(), &estimator,
                          [&](double t_s)
                          {
                            lose_every_half_second(&estimator, t_s);
                            if (std::abs(t_s - 38.0) < 1e-6)
                              reason_at_38 = estimator.healthReason(t_s);
                          });
  // Then OK until the vo_flicker_max_losses-th loss (37 s), DEGRADED (the controller holds),
  // LOST lost_timeout_s later (it lands), and OK again once the window holds fewer losses
  const double fifth_loss_s = 35.0 + 0.5 * (config.vo_flicker_max_losses - 1);
  EXPECT_TRUE(trace.healthIs(se::Health::kOk, 30.0, fifth_loss_s - 0.01));
  EXPECT_TRUE(trace.healthIs(se::Health::kDegraded, fifth_loss_s + 0.01,
                             fifth_loss_s + config.lost_timeout_s - 0.01));
  EXPECT_TRUE(trace.healthIs(se::Health::kLost, fifth_loss_s + config.lost_timeout_s + 0.01, 45.0));
  const double last_in_window_s = 44.5 - 0.5 * (config.vo_flicker_max_losses - 1);
  EXPECT_TRUE(
      trace.healthIs(se::Health::kOk, last_in_window_s + config.vo_flicker_window_s + 0.01, 70.0));
  EXPECT_NE(reason_at_38.find("vo_flicker_max_losses"), std::string::npos) << reason_at_38;
  // and off, the same VO keeps the health OK (each pose after a loss is fused)
  config.vo_flicker_max_losses = 0;
  se::StateEstimator off(config);
  const Trace ignored =
      fly(nominalEvents(), &off, [&](double t_s) { lose_every_half_second(&off, t_s); });
  EXPECT_TRUE(ignored.healthIs(se::Health::kOk, 30.0, 70.0));
}

TEST(StateEstimator, GivenTheVoLostForFortySecondsThenTheLaserHoldsTheHeight)
{
  // Given no VO in [20, 60) s, the laser and the barometer on
  se::StateEstimator::Config config;
  se::StateEstimator estimator(config);
  const Trace trace = fly(withoutVo(nominalEvents(), 20.0, 60.0), &estimator);
  // Then z stays within 3 cm of the truth through 0.4 m height oscillations
  const double max_z_error_m = trace.maxHeightError(20.0, 60.0);
  std::printf("[ figures  ] 40 s without VO: max z error %.2f cm with the laser\n",
              100 * max_z_error_m);
  EXPECT_LT(max_z_error_m, 0.03);
  EXPECT_TRUE(trace.healthIs(se::Health::kLost, 23.0, 60.0));

  // and without the laser, the barometer alone keeps it within its drift
  config.use_laser = false;
  se::StateEstimator baro_only(config);
  const Trace baro_trace = fly(withoutVo(nominalEvents(), 20.0, 60.0), &baro_only);
  std::printf("[ figures  ] 40 s without VO: max z error %.2f cm with the barometer alone\n",
              100 * baro_trace.maxHeightError(20.0, 60.0));
  EXPECT_LT(baro_trace.maxHeightError(20.0, 60.0), 0.25);
}

TEST(StateEstimator, GivenTheFlightThenTheBarometerBiasIsEstimated)
{
  // Given the nominal flight, the drift of the barometer (0.15 m, 60 s) known at each sample
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const se::TruthSample start = flight().at(0.0);
  const Eigen::Matrix3d R = start.orientation.toRotationMatrix();
  estimator.initialize(start.position_m, std::atan2(R(1, 0), R(0, 0)));
  double error_sq = 0.0;
  double bias_sq = 0.0;
  int samples = 0;
  for (const se::SensorEvent& e : nominalEvents())
  {
    if (e.type == Type::kImu)
      estimator.addImu(e.imu);
    else if (e.type == Type::kVo)
      estimator.addVoPose(e.vo);
    else if (e.type == Type::kLaser)
      estimator.addLaserRange(e.stamp_s, e.value);
    else
    {
      estimator.addBaroHeight(e.stamp_s, e.value);
      // When compared after the first 30 s
      if (e.stamp_s > 30.0)
      {
        error_sq += std::pow(estimator.state().baro_bias_m - e.true_baro_bias_m, 2);
        bias_sq += e.true_baro_bias_m * e.true_baro_bias_m;
        ++samples;
      }
    }
  }
  // Then the estimate follows the drift (its limit: a 5 cm noise at 50 Hz against a
  // 2.7 cm/sqrt(s) drift gives about 1.4 cm)
  const double error_rms_m = std::sqrt(error_sq / samples);
  const double bias_rms_m = std::sqrt(bias_sq / samples);
  std::printf("[ figures  ] barometer bias after 30 s: error RMS %.2f cm, bias RMS %.2f cm\n",
              100 * error_rms_m, 100 * bias_rms_m);
  EXPECT_LT(error_rms_m, 0.025);
  EXPECT_LT(error_rms_m, 0.2 * bias_rms_m);
  // and the gate refuses about its 0.1 % of barometer samples, not more
  EXPECT_LE(estimator.counters().baro.rejected(), 10u);
}

TEST(StateEstimator, GivenVoPosesOlderThanTheBufferThenTheyAreRejectedAndCounted)
{
  // Given VO poses 1.5 s late, beyond buffer_duration_s (1 s)
  se::SensorSimulationConfig sensors;
  sensors.vo_min_delay_s = sensors.vo_max_delay_s = 1.5;
  std::vector<se::SensorEvent> events = se::simulateSensors(flight(), sensors);
  events.erase(std::remove_if(events.begin(), events.end(),
                              [](const se::SensorEvent& e)
                              { return e.arrival_s > flight().config().duration_s; }),
               events.end());
  const long vo_arrived =
      std::count_if(events.begin(), events.end(),
                    [](const se::SensorEvent& e)
                    { return e.type == Type::kVo && e.arrival_s <= flight().config().duration_s; });
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const Trace trace = fly(events, &estimator);
  // Then none is fused, each one that arrived is counted, and the health says so
  EXPECT_EQ(estimator.counters().vo.accepted, 0u);
  EXPECT_EQ(static_cast<long>(estimator.counters().vo.rejected_too_old), vo_arrived);
  EXPECT_TRUE(trace.healthIs(se::Health::kLost, 3.1, 70.0));
}

TEST(StateEstimator, GivenTheVehicleOnTheGroundThenZeroVelocityHoldsItsPosition)
{
  // Given 30 s standing on the floor, no VO
  const se::SyntheticFlight ground(standingOnTheFloor(30.0));
  std::vector<se::SensorEvent> events = se::simulateSensors(ground, se::SensorSimulationConfig{});
  events.erase(std::remove_if(events.begin(), events.end(),
                              [](const se::SensorEvent& e) { return e.type == Type::kVo; }),
               events.end());
  // When the flight status says on the ground, and when it does not
  se::StateEstimator grounded(se::StateEstimator::Config{});
  grounded.setOnGround(true);
  se::StateEstimator floating(se::StateEstimator::Config{});
  const se::FlightErrors grounded_errors = se::runFlight(ground, events, &grounded, 0.0);
  const se::FlightErrors floating_errors = se::runFlight(ground, events, &floating, 0.0);
  // Then zero-velocity updates hold it within centimetres, and it drifts away without them
  std::printf(
      "[ figures  ] 30 s on the ground without VO: max position error %.2f cm with "
      "zero velocity (velocity RMS %.2f cm/s), %.0f cm without\n",
      100 * grounded_errors.max_position_error_m, 100 * grounded_errors.velocity_rms_mps,
      100 * floating_errors.max_position_error_m);
  EXPECT_LT(grounded_errors.max_position_error_m, 0.03);
  EXPECT_LT(grounded_errors.velocity_rms_mps, 0.01);
  EXPECT_GT(grounded.counters().zero_velocity.accepted, 250u);
  EXPECT_GT(floating_errors.max_position_error_m, 10.0 * grounded_errors.max_position_error_m);
}

TEST(StateEstimator, GivenAnEstimateRunningAwayWhenTheVehicleIsOnTheGroundThenZeroVelocityStopsIt)
{
  // Given a vehicle standing on the floor for 40 s whose VO, for its first 10 s, reports it
  // accelerating to 0.5 m/s along x (the filter ends up following it: a velocity it is sure
  // of), then stands still where it got to and re-anchors on the estimate whenever asked, as
  // the flight status says "on the ground": the state after a failsafe
  // landing on a wrong estimate. (In the tunnel mission on VO, 2026-12-17, the estimate ran
  // 1.4 km away in the 95 s after such a landing, with a velocity error growing at 0.3 m/s^2;
  // this synthetic case does not reproduce that growth, only the refusals.)
  const se::SyntheticFlight ground(standingOnTheFloor(40.0));
  std::vector<se::SensorEvent> events = se::simulateSensors(ground, se::SensorSimulationConfig{});
  constexpr double kLandedS = 10.0;
  const auto wrong_x = [](double t) { return t < 5.0 ? 0.05 * t * t : 1.25 + 0.5 * (t - 5.0); };
  for (se::SensorEvent& e : events)
    if (e.type == Type::kVo)
      e.vo.position_m.x() += wrong_x(std::min(e.vo.t_s, kLandedS));
  // When the estimator gets the on-ground status from then on
  const auto land = [&](se::StateEstimator* estimator, double* speed_at_landing_mps,
                        Eigen::Vector3d* position_at_15_m)
  {
    std::uint32_t requests = 0;
    std::vector<se::SensorEvent> flown = events;  // the re-anchoring rewrites its VO poses
    return fly(flown, estimator,
               [&, estimator, speed_at_landing_mps, position_at_15_m](double t_s)
               {
                 if (t_s >= kLandedS && *speed_at_landing_mps == 0.0)
                 {
                   *speed_at_landing_mps = estimator->state().velocity_mps.norm();
                   estimator->setOnGround(true);
                 }
                 if (std::abs(t_s - 15.0) < 0.005)
                   *position_at_15_m = estimator->state().position_m;
                 if (t_s < kLandedS || estimator->counters().vo_reanchor_requests == requests)
                   return;
                 // Re-anchored: the VO's later poses start from the estimate's position.
                 requests = estimator->counters().vo_reanchor_requests;
                 const Eigen::Vector3d anchor = estimator->state().position_m;
                 for (se::SensorEvent& e : flown)
                   if (e.type == Type::kVo && e.vo.t_s > t_s + 0.1)
                     e.vo.position_m = anchor;
               });
  };
  se::StateEstimator::Config config;
  se::StateEstimator estimator(config);
  double speed_at_landing_mps = 0.0;
  Eigen::Vector3d position_at_15_m = Eigen::Vector3d::Zero();
  land(&estimator, &speed_at_landing_mps, &position_at_15_m);
  const se::EstimatorCounters& c = estimator.counters();
  const double moved_m = (estimator.state().position_m - position_at_15_m).norm();
  // and without the reset
  config.zero_velocity_reset_after_rejections = 0;
  se::StateEstimator without(config);
  double speed_without_mps = 0.0;
  Eigen::Vector3d position_without_at_15_m = Eigen::Vector3d::Zero();
  land(&without, &speed_without_mps, &position_without_at_15_m);
  const double moved_without_m = (without.state().position_m - position_without_at_15_m).norm();
  std::printf(
      "[ figures  ] on the ground with a wrong %.2f m/s: %.3f m/s after 30 s, moved %.2f m in "
      "the last 25 s (zero-velocity updates %u accepted, %u refused, %u resets); without the "
      "reset %.3f m/s, moved %.2f m (%u accepted, %u refused)\n",
      speed_at_landing_mps, estimator.state().velocity_mps.norm(), moved_m,
      c.zero_velocity.accepted, c.zero_velocity.rejected_gate, c.zero_velocity_resets,
      without.state().velocity_mps.norm(), moved_without_m,
      without.counters().zero_velocity.accepted, without.counters().zero_velocity.rejected_gate);
  // Then the estimate was running away; a run of refused zero-velocity updates resets its
  // velocity once, and every later one is accepted
  EXPECT_GT(speed_at_landing_mps, 0.3);
  EXPECT_EQ(c.zero_velocity_resets, 1u);
  EXPECT_EQ(
      c.zero_velocity.rejected_gate,
      static_cast<unsigned>(se::StateEstimator::Config{}.zero_velocity_reset_after_rejections));
  EXPECT_LT(estimator.state().velocity_mps.norm(), 0.03);
  EXPECT_LT(moved_m, 0.05);
  // where without the reset the gate refuses them for seconds
  EXPECT_GT(without.counters().zero_velocity.rejected_gate, 20u);
}

namespace
{
// A vehicle standing still with roll 0.1 rad: its noise-free IMU samples at 100 Hz.
se::ImuSample tiltedImuAt(double t_s, const Eigen::Quaterniond& orientation)
{
  se::ImuSample sample;
  sample.t_s = t_s;
  sample.specific_force_mps2 = orientation.conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81);
  return sample;
}
const Eigen::Quaterniond kTilted(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));

double rollOf(const Eigen::Quaterniond& q)
{
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(2, 1), R(2, 2));
}
}  // namespace

TEST(StateEstimator, GivenLevelingSamplesWhenStandingTiltedThenTheInitialRollIsTheFloors)
{
  se::StateEstimator::Config config;
  config.leveling_samples = 20;
  se::StateEstimator estimator(config);
  estimator.initialize(Eigen::Vector3d::Zero(), 0.5);
  for (int k = 1; k <= 30; ++k)
    estimator.addImu(tiltedImuAt(0.01 * k, kTilted));
  EXPECT_NEAR(rollOf(estimator.state().orientation), 0.1, 1e-6);
  const Eigen::Matrix3d R = estimator.state().orientation.toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.5, 1e-6);
}

TEST(StateEstimator, GivenTheAutopilotAttitudeWhenFusedThenTheTiltFollowsIt)
{
  // Given a vehicle standing with roll 0.1 rad, the filter starting level, no VO
  se::StateEstimator::Config config;
  config.use_attitude = true;
  se::StateEstimator with_attitude(config);
  se::StateEstimator without_attitude(se::StateEstimator::Config{});
  for (se::StateEstimator* estimator : {&with_attitude, &without_attitude})
  {
    estimator->initialize(Eigen::Vector3d::Zero(), 0.5);
    estimator->setOnGround(true);
    for (int k = 1; k <= 500; ++k)
    {
      estimator->addImu(tiltedImuAt(0.01 * k, kTilted));
      estimator->addAttitude(0.01 * k, kTilted);
    }
  }
  // Then the attitude updates bring the roll to the autopilot's; without them the tilt is
  // taken for an accelerometer bias (the two are the same thing standing still)
  EXPECT_NEAR(rollOf(with_attitude.state().orientation), 0.1, 0.01);
  EXPECT_LT(std::abs(rollOf(without_attitude.state().orientation)), 0.05);
  EXPECT_GT(with_attitude.counters().attitude.accepted, 400u);
  EXPECT_EQ(without_attitude.counters().attitude.accepted, 0u);
}

TEST(StateEstimator, GivenAnInvalidConfigThenValidateNamesTheField)
{
  EXPECT_EQ(se::validate(se::StateEstimator::Config{}), "");
  se::StateEstimator::Config config;
  config.vo_gate_probability = 1.0;
  EXPECT_EQ(se::validate(config).rfind("vo_gate_probability", 0), 0u) << se::validate(config);
  config = se::StateEstimator::Config{};
  config.lost_timeout_s = 0.1;
  EXPECT_EQ(se::validate(config).rfind("lost_timeout_s", 0), 0u) << se::validate(config);
  config = se::StateEstimator::Config{};
  config.ekf.accel_noise_density_mps2_sqrt_hz = -1.0;
  EXPECT_EQ(se::validate(config).rfind("ekf/accel_noise_density_mps2_sqrt_hz", 0), 0u)
      << se::validate(config);
}
