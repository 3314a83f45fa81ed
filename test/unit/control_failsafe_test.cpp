// The failsafe monitor alone: each trigger, its action, its reason and its timer.
#include "surface_teleop/control/failsafe_monitor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace surface_teleop::control;

namespace
{
FailsafeInputs flying(double now_s)
{
  FailsafeInputs in;
  in.now_s = now_s;
  in.in_air = true;
  in.operator_flown = true;
  return in;
}

bool mentions(const FailsafeStatus& s, const std::string& text)
{
  return s.reason.find(text) != std::string::npos;
}

}  // namespace

TEST(FailsafeMonitor, GivenLinkLostThenHoldWithCountdownThenLandAfterLinkLostLandS)
{
  FailsafeMonitor monitor;  // the defaults: 30 s
  EXPECT_EQ(monitor.update(flying(0.0)).action, FailsafeAction::kNone);
  FailsafeInputs in = flying(10.0);
  in.link_ok = false;
  in.link_reason = "no valid command within guard/timeout_s";
  FailsafeStatus s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kHold);
  EXPECT_TRUE(s.link_lost);
  EXPECT_TRUE(mentions(s, "operator link lost")) << s.reason;
  EXPECT_NEAR(s.land_in_s, 30.0, 1e-9);
  in.now_s = 39.9;
  s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kHold);
  EXPECT_NEAR(s.land_in_s, 0.1, 1e-6);
  in.now_s = 40.0;
  s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kLand);
  EXPECT_TRUE(mentions(s, "landing: operator link lost")) << s.reason;
  EXPECT_TRUE(s.land_may_back_away);  // the pose is fine: the landing backs away first
}

TEST(FailsafeMonitor, GivenLinkBackBeforeTheLandThenNoneAndTheTimerStartsAfresh)
{
  FailsafeMonitor monitor;
  FailsafeInputs in = flying(0.0);
  in.link_ok = false;
  monitor.update(in);
  in.now_s = 29.0;
  EXPECT_EQ(monitor.update(in).action, FailsafeAction::kHold);
  in.link_ok = true;
  in.now_s = 29.5;
  EXPECT_EQ(monitor.update(in).action, FailsafeAction::kNone);
  in.link_ok = false;
  in.now_s = 30.0;
  EXPECT_NEAR(monitor.update(in).land_in_s, 30.0, 1e-9);  // not 0.5 s: a new loss
}

TEST(FailsafeMonitor, GivenLinkBackAfterTheLandThenTheLandingGoesOnUntilOnTheGround)
{
  FailsafeConfig config;
  config.link_lost_land_s = 5.0;
  FailsafeMonitor monitor(config);
  FailsafeInputs in = flying(0.0);
  in.link_ok = false;
  monitor.update(in);
  in.now_s = 5.0;
  ASSERT_EQ(monitor.update(in).action, FailsafeAction::kLand);
  in.operator_flown = false;  // the controller lands
  in.link_ok = true;
  in.now_s = 6.0;
  EXPECT_EQ(monitor.update(in).action, FailsafeAction::kLand);
  in.in_air = false;  // on the ground
  EXPECT_EQ(monitor.update(in).action, FailsafeAction::kNone);
}

TEST(FailsafeMonitor, GivenLinkLostOnTheGroundOrDuringTakeoffThenNoTimer)
{
  FailsafeConfig config;
  config.link_lost_land_s = 1.0;
  FailsafeMonitor monitor(config);
  FailsafeInputs in;
  in.link_ok = false;
  for (double t = 0.0; t < 5.0; t += 0.1)
  {
    in.now_s = t;
    in.in_air = t > 2.0;  // the autopilot's take-off: the operator is not needed yet
    EXPECT_NE(monitor.update(in).action, FailsafeAction::kLand) << t;
  }
}

TEST(FailsafeMonitor, GivenNoOdometryThenHoldThenLandWithoutBackAwayAfterOdometryLostLandS)
{
  FailsafeMonitor monitor;  // 3 s
  FailsafeInputs in = flying(1.0);
  in.odometry_ok = false;
  in.odometry_age_s = 1.0;
  FailsafeStatus s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kHold);
  EXPECT_TRUE(s.odometry_lost);
  EXPECT_TRUE(mentions(s, "no odometry for 1.0 s")) << s.reason;
  EXPECT_NEAR(s.land_in_s, 2.0, 1e-9);
  in.odometry_age_s = 2.99;
  EXPECT_EQ(monitor.update(in).action, FailsafeAction::kHold);
  in.odometry_age_s = 3.0;
  s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kLand);
  EXPECT_FALSE(s.land_may_back_away);  // no pose to back away on
  // The odometry back: the landing goes on.
  in.odometry_ok = true;
  in.odometry_age_s = 0.0;
  EXPECT_EQ(monitor.update(in).action, FailsafeAction::kLand);
}

TEST(FailsafeMonitor, GivenEstimatorDegradedThenHoldAndLostThenLandAtOnce)
{
  FailsafeMonitor monitor;
  FailsafeInputs in = flying(0.0);
  in.localization = LocalizationHealth::kDegraded;
  in.localization_reason = "no VO for 0.4 s";
  FailsafeStatus s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kHold);
  EXPECT_TRUE(s.odometry_lost);
  EXPECT_TRUE(mentions(s, "DEGRADED (no VO for 0.4 s)")) << s.reason;
  in.localization = LocalizationHealth::kLost;
  s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kLand);
  EXPECT_FALSE(s.land_may_back_away);
}

TEST(FailsafeMonitor, GivenBatteryThenWarnBelowTheFirstLevelAndLandBelowTheSecond)
{
  FailsafeMonitor monitor;  // 30 %, 15 %
  FailsafeStatus s = monitor.update(flying(0.0));
  EXPECT_TRUE(std::isnan(s.battery_percent));  // never heard: no battery failsafe
  EXPECT_EQ(s.action, FailsafeAction::kNone);
  monitor.onBattery(31.0);
  EXPECT_EQ(monitor.update(flying(1.0)).action, FailsafeAction::kNone);
  monitor.onBattery(29.0);
  s = monitor.update(flying(2.0));
  EXPECT_EQ(s.action, FailsafeAction::kWarn);
  EXPECT_TRUE(s.battery_low);
  EXPECT_TRUE(mentions(s, "battery 29.0 % below 30 %")) << s.reason;
  monitor.onBattery(std::numeric_limits<double>::quiet_NaN());  // ignored
  EXPECT_EQ(monitor.update(flying(3.0)).battery_percent, 29.0);
  monitor.onBattery(14.9);
  s = monitor.update(flying(4.0));
  EXPECT_EQ(s.action, FailsafeAction::kLand);
  EXPECT_TRUE(s.battery_critical);
  EXPECT_TRUE(s.land_may_back_away);
  EXPECT_TRUE(mentions(s, "landing: battery 14.9 % below 15 %")) << s.reason;
  // On the ground: a warning (the controller refuses the take-off), no landing.
  FailsafeInputs ground;
  ground.now_s = 5.0;
  s = monitor.update(ground);
  EXPECT_EQ(s.action, FailsafeAction::kWarn);
  EXPECT_TRUE(mentions(s, "take-off refused")) << s.reason;
}

TEST(FailsafeMonitor, GivenSeveralTriggersThenTheMostSevereActsAndEveryReasonIsShown)
{
  FailsafeMonitor monitor;
  monitor.onBattery(25.0);
  FailsafeInputs in = flying(0.0);
  in.link_ok = false;
  in.odometry_ok = false;
  in.odometry_age_s = 0.5;
  const FailsafeStatus s = monitor.update(in);
  EXPECT_EQ(s.action, FailsafeAction::kHold);
  EXPECT_TRUE(mentions(s, "operator link lost")) << s.reason;
  EXPECT_TRUE(mentions(s, "no odometry")) << s.reason;
  EXPECT_TRUE(mentions(s, "battery 25.0 %")) << s.reason;
  EXPECT_NEAR(s.land_in_s, 2.5, 1e-9);  // the odometry's landing comes first
}

TEST(FailsafeConfig, InvalidValuesAreRefusedNamingTheField)
{
  FailsafeConfig c;
  EXPECT_EQ(validate(c), "");
  c.battery_land_percent = 40.0;  // above the warning
  EXPECT_EQ(validate(c).rfind("battery_land_percent", 0), 0u) << validate(c);
  EXPECT_THROW(FailsafeMonitor{c}, std::invalid_argument);
  c = FailsafeConfig();
  c.link_lost_land_s = 0.0;
  EXPECT_EQ(validate(c).rfind("link_lost_land_s", 0), 0u) << validate(c);
  c = FailsafeConfig();
  c.odometry_lost_land_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate(c).rfind("odometry_lost_land_s", 0), 0u) << validate(c);
}
