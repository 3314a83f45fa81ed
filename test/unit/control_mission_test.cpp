// The mission around the controller, and closed-loop properties on an ideal double
// integrator (eq. 15) driven through the roll / pitch / thrust decomposition.
#include "surface_teleop/control/surface_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

using namespace surface_teleop::control;
using Eigen::Vector3d;

namespace
{
constexpr double kDt = 0.01;  // the paper's 100 Hz state estimate

SurfaceSpec cylinder()
{
  SurfaceSpec s;
  s.type = SurfaceType::kCylinder;
  s.point = Vector3d(0.0, 0.0, 1.0);
  s.radius_m = 4.5;
  s.height_m = 7.0;
  return s;
}

// Ideal vehicle: the attitude and thrust are reached at once (eq. 15 with u from them).
struct DoubleIntegrator
{
  VehicleState s;
  StateFeedbackConfig fb;
  Vector3d disturbance = Vector3d::Zero();  // e.g. wind or an imbalance (m/s^2)
  double attitude_lag_s = 0.0;              // first-order response of the acceleration
  double yaw_rate_lag_s = 0.0;              // first-order response of the yaw rate
  Vector3d applied = Vector3d::Zero();
  double yaw_rate = 0.0;
  void step(const ControlOutput& out, double dt)
  {
    if (out.send_setpoint)
    {
      const Eigen::Matrix3d r = (Eigen::AngleAxisd(s.yaw_rad, Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(out.attitude.pitch_rad, Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(out.attitude.roll_rad, Vector3d::UnitX()))
                                    .toRotationMatrix();
      const Vector3d a = r * Vector3d::UnitZ() * fb.gravity_mps2 * out.attitude.thrust_percent /
                             fb.hover_thrust_percent -
                         Vector3d(0.0, 0.0, fb.gravity_mps2) + disturbance;
      applied += (attitude_lag_s > 0.0 ? dt / attitude_lag_s : 1.0) * (a - applied);
      s.position += dt * s.velocity + 0.5 * dt * dt * applied;
      s.velocity += dt * applied;
      yaw_rate +=
          (yaw_rate_lag_s > 0.0 ? dt / yaw_rate_lag_s : 1.0) * (out.yaw_rate_cmd_radps - yaw_rate);
      s.yaw_rad += dt * yaw_rate;
    }
    s.stamp_s += dt;
  }
};

class MissionTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    controller.setTransitionCallback([this](MissionState, MissionState to, const std::string&)
                                     { transitions.push_back(to); });
    std::string reason;
    ASSERT_TRUE(controller.setSurface(cylinder(), &reason)) << reason;
    mav.s.position = Vector3d(7.0, 0.0, 0.0);
  }

  ControlOutput tick(const OperatorCommand* command = nullptr)
  {
    if (command)
    {
      OperatorCommand c = *command;
      c.sequence = ++sequence;
      controller.onOperatorCommand(c, mav.s.stamp_s, nullptr);
    }
    const ControlOutput out = controller.update(mav.s, kDt);
    mav.step(out, kDt);
    return out;
  }

  // Take off (the autopilot climbs the MAV to 1.2 m) and ask for the approach.
  void takeOffAndEngage()
  {
    std::string reason;
    controller.takeoffStarted(mav.s.stamp_s);
    tick();
    mav.s.position.z() = 1.2;
    controller.onFlightStatus(FlightStatus::kInAirStandby, mav.s.stamp_s);
    tick();
    ASSERT_TRUE(controller.requestEngage(&reason)) << reason;
  }

  // Take off (the autopilot climbs the MAV to 1.2 m) and fly onto the surface.
  void takeOffAndApproach()
  {
    std::string reason;
    ASSERT_TRUE(controller.canTakeoff(&reason)) << reason;
    controller.takeoffStarted(mav.s.stamp_s);
    EXPECT_FALSE(tick().send_setpoint);  // the autopilot flies its task
    mav.s.position.z() = 1.2;
    controller.onFlightStatus(FlightStatus::kInAirStandby, mav.s.stamp_s);
    ControlOutput out = tick();
    ASSERT_EQ(out.state, MissionState::kHold);
    EXPECT_LT((out.xi_des - Vector3d(7.0, 0.0, 1.2)).norm(), 0.01);
    ASSERT_TRUE(controller.requestEngage(&reason)) << reason;
    Vector3d previous = out.xi_des;
    for (int k = 0; k < 3000 && controller.state() == MissionState::kApproach; ++k)
    {
      out = tick();
      // Never jumping: the reference moves at the approach speed at most.
      EXPECT_LE((out.xi_des - previous).norm(),
                controller.config().mission.approach_speed_mps * kDt + 1e-9);
      previous = out.xi_des;
    }
    ASSERT_EQ(controller.state(), MissionState::kHold);
    EXPECT_LT(controller.surface()->distance(mav.s.position),
              controller.config().mission.capture_distance_m);
    for (int k = 0; k < 200; ++k)  // the operator takes the sticks two seconds later
      tick();
  }

  SurfaceController controller;
  DoubleIntegrator mav;
  std::vector<MissionState> transitions;
  std::uint32_t sequence = 0;
};

}  // namespace

TEST_F(MissionTest, GivenTakeoffEngageAndInputThenTeleopStaysOnCylinder)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;   // around the pillar
  c.v3_mps = 0.25;  // and up
  double worst = 0.0;
  for (int k = 0; k < 1500; ++k)
  {
    const ControlOutput out = tick(&c);
    worst = std::max(worst, controller.surface()->distance(mav.s.position));
    EXPECT_EQ(out.state, MissionState::kTeleop);
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(mav.s.position.z(), 1.2 + 2.0);  // it climbed with the input
  // Released enable: the MAV holds on the surface.
  c.enable = false;
  ControlOutput out = tick(&c);
  EXPECT_EQ(out.state, MissionState::kHold);
  EXPECT_TRUE(out.on_surface);
  EXPECT_LT(controller.surface()->distance(out.xi_des), 1e-9);
}

TEST_F(MissionTest, GivenPushAgainstTopEdgeThenMavStaysBelowIt)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v3_mps = 0.5;  // straight up, for longer than the 7 m height needs
  double highest = 0.0;
  bool fence = false;
  for (int k = 0; k < 3000; ++k)
  {
    const ControlOutput out = tick(&c);
    highest = std::max(highest, mav.s.position.z());
    for (const std::string& e : out.active_edges)
      fence = fence || e == "top";
  }
  EXPECT_TRUE(fence);
  EXPECT_LT(highest, 8.0 + 0.1);  // top edge at 1 + 7 m
  EXPECT_GT(highest, 8.0 - 0.2);  // and it went up to the fence
}

TEST_F(MissionTest, GivenNanCommandThenRejectedAndLastGoodKeptUntilTimeout)
{
  takeOffAndApproach();
  OperatorCommand good;
  good.enable = true;
  good.v2_mps = 0.4;
  for (int k = 0; k < 50; ++k)
    tick(&good);
  OperatorCommand bad = good;
  bad.v2_mps = std::nan("");
  bad.sequence = ++sequence;
  std::string reason;
  EXPECT_FALSE(controller.onOperatorCommand(bad, mav.s.stamp_s, &reason));
  EXPECT_NE(reason.find("non-finite"), std::string::npos);
  EXPECT_EQ(controller.rejectedCommands(), 1u);
  // Within the timeout the last good command is used.
  ControlOutput out = tick();
  EXPECT_EQ(out.state, MissionState::kTeleop);
  EXPECT_NEAR(out.v_operator.x(), 0.4, 1e-12);
  // After the timeout: zero velocity, hold on the surface.
  for (int k = 0; k < 60; ++k)
    out = tick();
  EXPECT_FALSE(out.link_ok);
  EXPECT_EQ(out.state, MissionState::kHold);
  EXPECT_EQ(out.v_operator, Eigen::Vector2d::Zero());
}

TEST_F(MissionTest, GivenInvalidSurfaceThenRefusedAndCurrentKept)
{
  SurfaceSpec bad = cylinder();
  bad.radius_m = -2.0;
  std::string reason;
  EXPECT_FALSE(controller.setSurface(bad, &reason));
  EXPECT_NE(reason.find("radius"), std::string::npos);
  ASSERT_TRUE(controller.surface());
  EXPECT_EQ(controller.surface()->type(), SurfaceType::kCylinder);
  EXPECT_NEAR(controller.surface()->distance(Vector3d(4.5, 0.0, 2.0)), 0.0, 1e-12);
}

TEST_F(MissionTest, GivenNewSurfaceInFlightThenHoldUntilEngaged)
{
  takeOffAndApproach();
  SurfaceSpec bigger = cylinder();
  bigger.radius_m = 5.5;
  ASSERT_TRUE(controller.setSurface(bigger, nullptr));
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;
  ControlOutput out;
  for (int k = 0; k < 100; ++k)
    out = tick(&c);
  EXPECT_EQ(out.state, MissionState::kHold);  // sticks alone do not fly onto a new surface
  EXPECT_FALSE(out.on_surface);
  ASSERT_TRUE(controller.requestEngage(nullptr));
  EXPECT_EQ(controller.state(), MissionState::kApproach);
}

TEST_F(MissionTest, GivenLandingThenIdleWhenOnGround)
{
  std::string reason;
  EXPECT_FALSE(controller.canLand(&reason));  // on the ground already
  EXPECT_FALSE(controller.requestEngage(&reason));
  takeOffAndApproach();
  ASSERT_TRUE(controller.canLand(&reason));
  controller.landingStarted();
  EXPECT_FALSE(tick().send_setpoint);
  controller.onFlightStatus(FlightStatus::kOnGroundStandby, mav.s.stamp_s);
  EXPECT_EQ(controller.state(), MissionState::kIdle);
  const std::vector<MissionState> expected = {MissionState::kTakingOff, MissionState::kHold,
                                              MissionState::kApproach,  MissionState::kHold,
                                              MissionState::kLanding,   MissionState::kIdle};
  EXPECT_EQ(transitions, expected);
}

TEST_F(MissionTest, GivenZeroInputThenHoldAndNoDrift)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;
  for (int k = 0; k < 200; ++k)
    tick(&c);
  c.v2_mps = 0.0;
  ControlOutput out;
  for (int k = 0; k < 300; ++k)
    out = tick(&c);
  EXPECT_EQ(out.state, MissionState::kHold);
  const Vector3d hold_point = out.xi_des;
  EXPECT_LT(controller.surface()->distance(hold_point), 1e-9);
  for (int k = 0; k < 800; ++k)
    out = tick(&c);
  EXPECT_EQ(out.xi_des, hold_point);                      // the reference does not wander
  EXPECT_LT((mav.s.position - hold_point).norm(), 0.01);  // and the MAV settles on it
}

// Holds on the cylinder under a constant push of 0.3 m/s^2 outward (0.9 N on a 3 kg MAV: a
// gust of about 1.5 m/s) and returns the final distance to the surface.
double holdUnderConstantPush(bool observer)
{
  ControllerConfig config;
  config.disturbance.enabled = observer;
  SurfaceController controller(config);
  controller.setSurface(cylinder(), nullptr);
  DoubleIntegrator mav;
  mav.s.position = Vector3d(4.5, 0.0, 3.0);
  controller.takeoffStarted(0.0);
  controller.update(mav.s, kDt);
  controller.onFlightStatus(FlightStatus::kInAirStandby, 0.0);
  for (int k = 0; k < 500; ++k)
    mav.step(controller.update(mav.s, kDt), kDt);
  controller.requestEngage(nullptr);
  mav.disturbance = Vector3d(0.3, 0.0, 0.1);  // outward and upward
  ControlOutput out;
  OperatorCommand idle;  // the operator is there, hands off the sticks
  idle.enable = true;
  for (int k = 0; k < 3000; ++k)
  {
    controller.onOperatorCommand(idle, mav.s.stamp_s, nullptr);
    out = controller.update(mav.s, kDt);
    mav.step(out, kDt);
  }
  if (observer)
    EXPECT_LT((out.disturbance - mav.disturbance).norm(), 0.01);
  return controller.surface()->distance(mav.s.position);
}

TEST(DisturbanceObserver, GivenConstantPushThenNoSteadyErrorUnlikeThePaperLaw)
{
  const double without = holdUnderConstantPush(false);
  const double with = holdUnderConstantPush(true);
  EXPECT_GT(without, 0.1);  // d / K_p = 0.3 / 2.0 m radially
  EXPECT_LT(with, 0.005);
}

// Flies up the tunnel's right side, over the junction and across the top at full speed on a
// vehicle with the M100's 0.2 s attitude lag; returns the largest distance to the surface.
double tunnelTransitionOvershoot(double junction_radius_m)
{
  ControllerConfig config;
  config.anticipation.tunnel_junction_radius_m = junction_radius_m;
  SurfaceController controller(config);
  SurfaceSpec s;
  s.type = SurfaceType::kTunnel;
  s.u_axis = Vector3d::UnitX();
  s.length_m = 16.5;
  s.height_m = 3.0;
  s.width_bottom_m = 8.0;
  s.width_top_m = 5.0;
  controller.setSurface(s, nullptr);
  DoubleIntegrator mav;
  mav.attitude_lag_s = 0.2;
  mav.s.position = Vector3d(0.0, -3.7, 0.6);  // on the right side
  controller.takeoffStarted(0.0);
  controller.update(mav.s, kDt);
  controller.onFlightStatus(FlightStatus::kInAirStandby, 0.0);
  controller.update(mav.s, kDt);
  EXPECT_TRUE(controller.requestEngage(nullptr));
  for (int k = 0; k < 1000; ++k)
    mav.step(controller.update(mav.s, kDt), kDt);
  OperatorCommand c;
  c.enable = true;
  c.v3_mps = 0.5;  // around the section: up the side, over the top
  double worst = 0.0;
  for (int k = 0; k < 1200; ++k)
  {
    c.sequence = k + 1;
    controller.onOperatorCommand(c, mav.s.stamp_s, nullptr);
    mav.step(controller.update(mav.s, kDt), kDt);
    worst = std::max(worst, controller.surface()->distance(mav.s.position));
  }
  EXPECT_GT(mav.s.position.y(), -1.0);  // it went over onto the top
  return worst;
}

TEST(TunnelAnticipation, GivenFullSpeedTransitionThenOvershootIsSmallerThanThePaperSwitch)
{
  const double paper = tunnelTransitionOvershoot(0.0);
  const double anticipated = tunnelTransitionOvershoot(0.2);
  EXPECT_LT(anticipated, 0.08);  // the 10 cm target, with a margin for the real vehicle
  EXPECT_LT(anticipated, 0.5 * paper);
}

TEST(CommandGuard, OutOfOrderAndOutOfRangeCommandsAreRefused)
{
  CommandGuard guard;
  OperatorCommand c;
  c.enable = true;
  c.sequence = 10;
  std::string reason;
  EXPECT_TRUE(guard.accept(c, 0.0, &reason));
  c.sequence = 9;
  EXPECT_FALSE(guard.accept(c, 0.01, &reason));
  EXPECT_NE(reason.find("out-of-order"), std::string::npos);
  c.sequence = 0;  // a restarted ground station
  EXPECT_TRUE(guard.accept(c, 0.02, &reason));
  c.sequence = 1;
  c.v3_mps = 40.0;
  EXPECT_FALSE(guard.accept(c, 0.03, &reason));
  c.v3_mps = 0.0;
  c.orientation_mode = 7;
  EXPECT_FALSE(guard.accept(c, 0.03, &reason));
  EXPECT_EQ(guard.rejectedCount(), 3u);
  EXPECT_TRUE(guard.current(0.5).enable);
  EXPECT_FALSE(guard.current(0.6).enable);  // default timeout 0.5 s after the last good one
}

TEST(CommandGuard, BacklogAfterAnOutageIsRefusedWhateverTheClockOffset)
{
  CommandGuard guard;
  const double clock_offset = 1234.5;  // the ground station's clock is far from ours
  OperatorCommand c;
  c.enable = true;
  std::uint32_t seq = 0;
  // 50 Hz with 20 ms of transport delay.
  for (int k = 0; k < 100; ++k)
  {
    c.sequence = ++seq;
    c.stamp_s = 0.02 * k + clock_offset;
    EXPECT_TRUE(guard.accept(c, 0.02 * k + 0.02, nullptr));
  }
  // An 8 s outage, then the 400 queued commands arrive within 50 ms, then fresh ones.
  int accepted_stale = 0;
  std::string reason;
  for (int k = 100; k < 500; ++k)
  {
    c.sequence = ++seq;
    c.stamp_s = 0.02 * k + clock_offset;
    accepted_stale += guard.accept(c, 10.0 + 0.05 * (k - 100) / 400.0, &reason);
  }
  EXPECT_NE(reason.find("stale"), std::string::npos);
  // Only those of the last max_delay_s (plus the 1 % baseline creep over the outage) pass.
  EXPECT_LE(accepted_stale, 20);
  c.sequence = ++seq;
  c.stamp_s = 10.06 + clock_offset - 0.02;
  EXPECT_TRUE(guard.accept(c, 10.06, &reason)) << reason;
}

// An honest 50 Hz operator whose clock is `offset_s` from ours, with 10-40 ms of network delay.
struct HonestSender
{
  double offset_s = 500.0;
  std::uint32_t sequence = 0;
  std::mt19937 rng{7};
  OperatorCommand next(double send_time_s, double* arrival_s)
  {
    OperatorCommand c;
    c.enable = true;
    c.v2_mps = 0.3;
    c.sequence = ++sequence;
    c.stamp_s = send_time_s + offset_s;
    *arrival_s = send_time_s + std::uniform_real_distribution<double>(0.01, 0.04)(rng);
    return c;
  }
};

TEST(CommandGuard, OneFarFutureCommandIsRefusedAndDoesNotLockTheOperatorOut)
{
  CommandGuard guard;
  HonestSender sender;
  double arrival = 0.0;
  for (int k = 0; k < 100; ++k)
    ASSERT_TRUE(guard.accept(sender.next(0.02 * k, &arrival), arrival, nullptr));
  // Given a command stamped one hour ahead (a forger, or one bad clock reading) ...
  OperatorCommand future = sender.next(2.0, &arrival);
  future.stamp_s += 3600.0;
  std::string reason;
  EXPECT_FALSE(guard.accept(future, arrival, &reason));
  EXPECT_NE(reason.find("future"), std::string::npos) << reason;
  EXPECT_EQ(guard.futureCount(), 1u);
  // ... then every honest command of the next 15 s is still accepted (issue 11: 489 of 490
  // were refused).
  int refused = 0;
  for (int k = 101; k < 851; ++k)
    refused += !guard.accept(sender.next(0.02 * k, &arrival), arrival, &reason);
  EXPECT_EQ(refused, 0) << reason;
}

// Time from the sender's clock step until its commands are accepted again.
double recoveryAfterClockStep(double step_s)
{
  CommandGuard guard;
  HonestSender sender;
  double arrival = 0.0;
  for (int k = 0; k < 250; ++k)
    EXPECT_TRUE(guard.accept(sender.next(0.02 * k, &arrival), arrival, nullptr));
  sender.offset_s += step_s;
  const double step_time = 5.0;
  double recovered = -1.0;
  for (int k = 250; k < 750; ++k)
  {
    const double t = 0.02 * k;
    std::string reason;
    const bool accepted = guard.accept(sender.next(t, &arrival), arrival, &reason);
    if (accepted && recovered < 0.0)
      recovered = t - step_time;
    if (recovered >= 0.0)
    {
      EXPECT_TRUE(accepted) << "refused again " << t - step_time << " s after the step: " << reason;
    }
  }
  return recovered;
}

TEST(CommandGuard, ClockStepOfPlusOrMinusOneHourRecoversWithinOneSecond)
{
  for (double step : {3600.0, -3600.0, 30.0})
  {
    const double recovery = recoveryAfterClockStep(step);
    EXPECT_GE(recovery, 0.0) << "never recovered from a step of " << step << " s";
    EXPECT_LE(recovery, 1.0) << "step of " << step << " s";
  }
}

TEST(CommandGuard, TwoSendersWithTheirOwnClocksAndSequencesAreBothAccepted)
{
  // The ground station and a second operator station (another key) an hour apart.
  CommandGuard guard;
  HonestSender ground, other;
  other.offset_s = ground.offset_s + 3600.0;
  other.sequence = 5000;
  double arrival = 0.0;
  std::string reason;
  for (int k = 0; k < 200; ++k)
  {
    OperatorCommand a = ground.next(0.02 * k, &arrival);
    a.sender = 1;
    EXPECT_TRUE(guard.accept(a, arrival, &reason)) << reason;
    OperatorCommand b = other.next(0.02 * k + 0.01, &arrival);
    b.sender = 4;
    EXPECT_TRUE(guard.accept(b, arrival, &reason)) << reason;
  }
  EXPECT_EQ(guard.rejectedCount(), 0u);
  EXPECT_TRUE(guard.stampPlausible(1, ground.offset_s + 4.0, 4.01, 2.0, &reason));
  EXPECT_FALSE(guard.stampPlausible(1, other.offset_s + 4.0, 4.01, 2.0, &reason));
}

TEST(ControllerConfig, InvalidConfigIsRefusedNamingTheField)
{
  ControllerConfig c;
  c.mission.approach_speed_mps = 0.0;
  EXPECT_NE(validate(c).find("mission.approach_speed_mps"), std::string::npos);
  EXPECT_THROW(SurfaceController{c}, std::invalid_argument);
  EXPECT_EQ(validate(ControllerConfig()), "");
}

TEST_F(MissionTest, GivenLocalizationDegradedInTeleopThenHoldOnSurfaceAndResumeWhenOk)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;
  for (int k = 0; k < 200; ++k)
    ASSERT_EQ(tick(&c).state, MissionState::kTeleop);

  // When the estimator reports dead reckoning, the operator's input is no longer flown.
  controller.onLocalizationHealth(LocalizationHealth::kDegraded, "no VO for 0.4 s");
  ControlOutput out = tick(&c);
  EXPECT_EQ(out.state, MissionState::kHold);
  EXPECT_TRUE(out.on_surface);
  EXPECT_EQ(out.localization, LocalizationHealth::kDegraded);
  std::string reason;
  EXPECT_FALSE(controller.requestEngage(&reason));
  EXPECT_NE(reason.find("DEGRADED"), std::string::npos) << reason;
  EXPECT_FALSE(controller.landingWanted());
  double worst = 0.0;
  for (int k = 0; k < 100; ++k)
  {
    EXPECT_EQ(tick(&c).state, MissionState::kHold);  // the sticks are still pushed
    worst = std::max(worst, controller.surface()->distance(mav.s.position));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(mav.s.velocity.norm(), 0.2);  // it stopped

  // Then the input is flown again.
  controller.onLocalizationHealth(LocalizationHealth::kOk, "");
  tick(&c);
  EXPECT_EQ(tick(&c).state, MissionState::kTeleop);
}

TEST_F(MissionTest, GivenLocalizationLostThenLandingWantedAndTakeoffRefused)
{
  std::string reason;
  controller.onLocalizationHealth(LocalizationHealth::kDegraded, "VO not initialised");
  EXPECT_FALSE(controller.canTakeoff(&reason));
  EXPECT_NE(reason.find("localization"), std::string::npos) << reason;
  EXPECT_FALSE(controller.landingWanted());  // on the ground: nothing to land
  controller.onLocalizationHealth(LocalizationHealth::kOk, "");

  takeOffAndApproach();
  controller.onLocalizationHealth(LocalizationHealth::kLost, "no VO for 3 s");
  EXPECT_TRUE(controller.landingWanted());
  controller.landingStarted();
  EXPECT_EQ(controller.state(), MissionState::kLanding);
  EXPECT_FALSE(controller.landingWanted());
}

TEST_F(MissionTest, GivenLocalizationDegradedDuringApproachThenApproachResumesWhenOk)
{
  ASSERT_NO_FATAL_FAILURE(takeOffAndEngage());
  for (int k = 0; k < 100; ++k)
    tick();
  ASSERT_EQ(controller.state(), MissionState::kApproach);

  controller.onLocalizationHealth(LocalizationHealth::kDegraded, "VO lost");
  EXPECT_EQ(controller.state(), MissionState::kHold);
  const Vector3d held = tick().xi_des;
  for (int k = 0; k < 100; ++k)
    EXPECT_LT((tick().xi_des - held).norm(), 1e-9);  // the reference waits

  controller.onLocalizationHealth(LocalizationHealth::kOk, "");
  EXPECT_EQ(controller.state(), MissionState::kApproach);
  for (int k = 0; k < 3000 && controller.state() == MissionState::kApproach; ++k)
    tick();
  EXPECT_EQ(controller.state(), MissionState::kHold);
  EXPECT_LT(controller.surface()->distance(mav.s.position),
            controller.config().mission.capture_distance_m);
}

TEST_F(MissionTest, GivenLaggedVehicleWhenApproachingThenAtMost2cmPastTheSurface)
{
  // Approaching is when the MAV is closest to hitting a structure it has not been checked
  // against yet: it must not overshoot towards it.
  mav.attitude_lag_s = 0.25;
  ASSERT_NO_FATAL_FAILURE(takeOffAndEngage());
  double closest_radius = 1e9;
  OperatorCommand idle;  // the operator is there, hands off the sticks
  idle.enable = true;
  for (int k = 0; k < 3000; ++k)
  {
    tick(&idle);
    closest_radius = std::min(closest_radius, std::hypot(mav.s.position.x(), mav.s.position.y()));
  }
  EXPECT_EQ(controller.state(), MissionState::kHold);
  EXPECT_TRUE(tick().on_surface);
  EXPECT_GE(closest_radius, 4.5 - 0.02) << "overshoot towards the pillar";
}

TEST_F(MissionTest, GivenSmallCylinderAtFullSpeedThenAutomaticHeadingLagsUnder3Deg)
{
  SurfaceSpec small = cylinder();
  small.radius_m = 1.5;
  std::string reason;
  ASSERT_TRUE(controller.setSurface(small, &reason)) << reason;
  mav.s.position = Vector3d(3.0, 0.0, 0.0);
  mav.attitude_lag_s = 0.2;
  mav.yaw_rate_lag_s = 0.1;  // the M100's yaw-rate response (config/m100_sim.yaml)
  ASSERT_NO_FATAL_FAILURE(takeOffAndEngage());
  for (int k = 0; k < 3000 && controller.state() != MissionState::kHold; ++k)
    tick();
  for (int k = 0; k < 200; ++k)
    tick();
  ASSERT_EQ(controller.state(), MissionState::kHold);

  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;  // full speed around: the heading turns at v / r = 0.33 rad/s
  c.orientation_mode = static_cast<std::uint8_t>(OrientationMode::kAutomatic);
  double worst_deg = 0.0;
  for (int k = 0; k < 3000; ++k)
  {
    tick(&c);
    if (k < 1000)
      continue;  // the first turn towards the axis, from the take-off heading
    const double towards_axis = std::atan2(-mav.s.position.y(), -mav.s.position.x());
    worst_deg = std::max(worst_deg, std::abs(wrapAngle(towards_axis - mav.s.yaw_rad)) * 180 / M_PI);
  }
  EXPECT_EQ(controller.state(), MissionState::kTeleop);
  EXPECT_LT(worst_deg, 3.0);
}

// Issue 10, 4.c: commands are timed on the odometry's clock. With odometry that arrives 100 ms
// after its stamp, a command received at 1.1 s (node clock) is the state of 1.0 s (odometry
// clock): it must time out 0.5 s later on that clock, not 0.6 s.
TEST(ControllerClock, GivenOdometryLatencyThenTheGuardTimeoutIsNotStretched)
{
  SurfaceController controller;
  std::string reason;
  ASSERT_TRUE(controller.setSurface(cylinder(), &reason)) << reason;
  const double latency_s = 0.1;
  const double timeout_s = controller.config().guard.timeout_s;
  VehicleState s;
  s.position = Vector3d(7.0, 0.0, 1.2);
  bool commanded = false;
  double last_ok_s = -1.0;
  for (int k = 0; k <= 300; ++k)
  {
    s.stamp_s = 0.01 * k;
    s.received_s = s.stamp_s + latency_s;
    if (!commanded && s.stamp_s >= 1.0 - 1e-9)
    {
      OperatorCommand c;
      c.enable = true;
      c.sequence = 1;
      ASSERT_TRUE(controller.onOperatorCommand(c, s.received_s, &reason)) << reason;
      commanded = true;
    }
    if (controller.update(s, 0.01).link_ok)
      last_ok_s = s.stamp_s;
  }
  EXPECT_NEAR(last_ok_s, 1.0 + timeout_s, 0.011) << "the timeout stretched by the latency";
  EXPECT_NEAR(controller.controlTime(2.0), 2.0 - latency_s, 1e-9);
}

// Issue 11 part 2: operator link lost -> hold on the surface, land after link_lost_land_s,
// backing away from the surface first.
TEST_F(MissionTest, GivenLinkLostInTeleopThenHoldOnTheSurfaceAndLandBackingAwayAfterTheTimeout)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;
  for (int k = 0; k < 200; ++k)
    ASSERT_EQ(tick(&c).state, MissionState::kTeleop);
  const double lost_at_s = mav.s.stamp_s;
  ControlOutput out;
  while (controller.state() == MissionState::kTeleop)
    out = tick();
  EXPECT_LE(mav.s.stamp_s - lost_at_s, controller.config().guard.timeout_s + 0.02);
  EXPECT_EQ(out.state, MissionState::kHold);
  EXPECT_TRUE(out.on_surface);
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kHold);
  EXPECT_TRUE(controller.failsafe().link_lost);
  double worst = 0.0;
  while (controller.state() == MissionState::kHold)
  {
    tick();
    worst = std::max(worst, controller.surface()->distance(mav.s.position));
    ASSERT_LT(mav.s.stamp_s - lost_at_s, 40.0) << "no landing";
  }
  const double land_after_s = mav.s.stamp_s - lost_at_s - controller.config().guard.timeout_s;
  EXPECT_NEAR(land_after_s, controller.config().failsafe.link_lost_land_s, 0.05);
  EXPECT_LT(worst, 0.05);  // held on the surface meanwhile
  ASSERT_EQ(controller.state(), MissionState::kLanding);
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kLand);
  EXPECT_NE(controller.failsafe().reason.find("operator link lost"), std::string::npos);
  // It backs away from the pillar by the clearance, then hands over to the autopilot.
  for (int k = 0; k < 3000 && !controller.landingWanted(); ++k)
  {
    out = tick();
    EXPECT_TRUE(out.send_setpoint);
  }
  ASSERT_TRUE(controller.landingWanted());
  EXPECT_NEAR(controller.surface()->distance(mav.s.position),
              controller.config().mission.landing_clearance_m, 0.06);
  controller.landingStarted();
  EXPECT_FALSE(tick().send_setpoint);
  controller.onFlightStatus(FlightStatus::kOnGroundStandby, mav.s.stamp_s);
  EXPECT_EQ(controller.state(), MissionState::kIdle);
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kNone);
}

TEST_F(MissionTest, GivenLinkBackBeforeTheLandThenTheOperatorFliesAgain)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;
  for (int k = 0; k < 100; ++k)
    tick(&c);
  for (int k = 0; k < 1000; ++k)  // 10 s without commands
    tick();
  ASSERT_EQ(controller.state(), MissionState::kHold);
  EXPECT_GT(controller.failsafe().land_in_s, 15.0);
  tick(&c);
  EXPECT_EQ(tick(&c).state, MissionState::kTeleop);
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kNone);
}

// Odometry lost: no setpoint (the autopilot holds attitude-level), tele-operation stopped; back
// within odometry_lost_land_s the operator flies again, later the autopilot lands.
TEST_F(MissionTest, GivenOdometryLostThenTeleopStopsAndALongerLossLandsWithoutBackAway)
{
  takeOffAndApproach();
  OperatorCommand c;
  c.enable = true;
  c.v2_mps = 0.5;
  for (int k = 0; k < 200; ++k)
    tick(&c);
  const auto lose = [&](double duration_s)
  {
    const double until = mav.s.stamp_s + duration_s;
    while (mav.s.stamp_s < until - 1e-9)
    {
      mav.s.stamp_s += 0.1;  // the node's watchdog, 10 Hz; the odometry clock maps it
      controller.checkFailsafes(mav.s.stamp_s);
    }
  };
  lose(1.0);
  EXPECT_EQ(controller.state(), MissionState::kHold);
  EXPECT_TRUE(controller.failsafe().odometry_lost);
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kHold);
  EXPECT_NE(controller.failsafe().reason.find("no odometry"), std::string::npos);
  mav.s.position += Vector3d(0.0, 0.2, 0.0);  // drifted while the autopilot held it level
  tick(&c);
  const ControlOutput out = tick(&c);
  EXPECT_EQ(out.state, MissionState::kTeleop);  // the operator flies again
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kNone);

  lose(controller.config().failsafe.odometry_lost_land_s);
  EXPECT_EQ(controller.state(), MissionState::kLanding);
  EXPECT_TRUE(controller.landingWanted());  // at once: there is no pose to back away on
  EXPECT_FALSE(controller.failsafe().land_may_back_away);
  EXPECT_FALSE(tick(&c).send_setpoint);  // odometry back: the landing goes on
}

TEST_F(MissionTest, GivenBatteryBelowTheLandLevelThenTheMavBacksAwayAndLands)
{
  takeOffAndApproach();
  OperatorCommand idle;  // the operator is there, hands off the sticks
  idle.enable = true;
  controller.onBattery(29.0);
  tick(&idle);
  EXPECT_EQ(controller.failsafe().action, FailsafeAction::kWarn);
  EXPECT_EQ(controller.state(), MissionState::kHold);
  controller.onBattery(14.0);
  const ControlOutput out = tick(&idle);
  EXPECT_EQ(out.state, MissionState::kLanding);
  EXPECT_EQ(out.landing_phase, LandingPhase::kBackAway);
  for (int k = 0; k < 3000 && !controller.landingWanted(); ++k)
    tick();
  EXPECT_TRUE(controller.landingWanted());
  controller.landingStarted();
  controller.onFlightStatus(FlightStatus::kOnGroundStandby, mav.s.stamp_s);
  std::string reason;
  EXPECT_FALSE(controller.canTakeoff(&reason));
  EXPECT_NE(reason.find("battery"), std::string::npos) << reason;
}

// Issue 10, 1.e: beside a sloped plane (facing 30 deg upwards), a vertical descent from its
// bottom edge passes 0.63 m behind the slope continued downwards. The landing backs away so
// that neither it nor the descent comes closer than the clearance to that continued plane.
TEST_F(MissionTest, GivenSlopedPlaneWhenLandingThenThePathNeverGoesBehindThePlaneContinuedDown)
{
  const double tilt = 30.0 * M_PI / 180.0;
  SurfaceSpec plane;
  plane.type = SurfaceType::kPlane;
  plane.point = Vector3d(0.0, 0.0, 3.0);
  plane.u1 = Vector3d::UnitX();
  plane.u2 = Vector3d(0.0, std::sin(tilt), std::cos(tilt));  // up the slope, away from the MAV
  plane.width1_m = 6.0;
  plane.width2_m = 4.0;
  std::string reason;
  ASSERT_TRUE(controller.setSurface(plane, &reason)) << reason;
  const Vector3d n = plane.u1.cross(plane.u2);  // towards the MAV, and up
  const auto in_front = [&](const Vector3d& p) { return n.dot(p - plane.point); };
  const Vector3d bottom_edge = plane.point - 0.5 * plane.width2_m * plane.u2;
  ASSERT_LT(in_front(bottom_edge - Vector3d(0.0, 0.0, bottom_edge.z())), -0.6);

  mav.s.position = Vector3d(0.0, -4.0, 0.0);
  controller.takeoffStarted(mav.s.stamp_s);
  tick();
  mav.s.position.z() = 1.2;
  controller.onFlightStatus(FlightStatus::kInAirStandby, mav.s.stamp_s);
  tick();
  ASSERT_TRUE(controller.requestEngage(&reason)) << reason;
  for (int k = 0; k < 6000 && controller.state() != MissionState::kHold; ++k)
    tick();
  OperatorCommand down;
  down.enable = true;
  down.v3_mps = -0.5;  // onto the bottom edge
  for (int k = 0; k < 1000; ++k)
    tick(&down);
  // Held by the edge's fence: within its activation zone, max(d_act, 0.6 s * 0.5 m/s) = 0.3 m.
  ASSERT_LT((mav.s.position - bottom_edge).norm(), 0.3);

  ASSERT_TRUE(controller.requestLanding("test", &reason)) << reason;
  double closest = in_front(mav.s.position);
  for (int k = 0; k < 6000 && !controller.landingWanted(); ++k)
  {
    tick();
    closest = std::min(closest, in_front(mav.s.position));
  }
  ASSERT_TRUE(controller.landingWanted());
  controller.landingStarted();
  // The autopilot descends vertically to the take-off height.
  for (Vector3d p = mav.s.position; p.z() >= 0.0; p.z() -= 0.01)
    closest = std::min(closest, in_front(p));
  const double clearance = controller.config().mission.landing_clearance_m;
  EXPECT_GE(closest, -0.02) << "the landing went behind the plane";
  EXPECT_GE(in_front(Vector3d(mav.s.position.x(), mav.s.position.y(), 0.0)), clearance - 0.05);
}
