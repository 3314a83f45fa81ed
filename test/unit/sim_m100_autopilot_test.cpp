// DJI semantics of the simulated M100, flown through the whole simulator: tasks and flight
// status codes, authority, the flag choosing the mode, command latency, stopped streams.
#include "surface_teleop/sim/m100_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace surface_teleop
{
namespace sim
{
namespace
{
// No disturbance, an ideal supply and no ground effect: the DJI semantics alone, so that a
// thrust command holds a height exactly (each effect has its own test in sim_quadrotor_model).
M100Sim::Config calmConfig()
{
  M100Sim::Config config;
  config.vehicle.thrust_voltage_exponent = 0.0;
  config.vehicle.ground_effect_rotor_radius_m = 0.0;
  config.disturbance.mean_wind_mps = 0.0;
  config.disturbance.constant_force_z_n = 0.0;
  config.disturbance.turbulence_xy_mps = 0.0;
  config.disturbance.turbulence_z_mps = 0.0;
  config.disturbance.gust_rate_per_s = 0.0;
  config.disturbance.constant_force_x_n = 0.0;
  config.disturbance.constant_force_y_n = 0.0;
  return config;
}

const QuadrotorModel::State& state(const M100Sim& sim)
{
  return sim.vehicle().state();
}

// Steps for duration_s and returns the distinct flight status codes seen, in order.
std::vector<int> advanceRecordingStatus(M100Sim& sim, double duration_s)
{
  std::vector<int> codes;
  for (long i = 0; i < std::lround(duration_s / sim.stepDuration()); ++i)
  {
    sim.step();
    const int code = static_cast<int>(sim.autopilot().flightStatus());
    if (codes.empty() || codes.back() != code)
      codes.push_back(code);
  }
  return codes;
}

// Sends the same setpoint at 50 Hz, the stream rate DJI advises.
void stream(M100Sim& sim, const GenericSetpoint& setpoint, double duration_s,
            SetpointOutcome expected = SetpointOutcome::kAccepted)
{
  for (int i = 0; i < std::lround(duration_s * 50.0); ++i)
  {
    EXPECT_EQ(sim.submitSetpoint(setpoint).outcome, expected);
    sim.advance(0.02);
  }
}

GenericSetpoint setpoint(double x, double y, double z, double yaw, std::uint8_t flag)
{
  return GenericSetpoint{x, y, z, yaw, flag};
}

M100Sim airborne(M100Sim::Config config = calmConfig())
{
  M100Sim sim(config);
  EXPECT_TRUE(sim.startTask(Task::kTakeoff).result);
  sim.advance(8.0);
  EXPECT_EQ(sim.autopilot().flightStatus(), FlightStatus::kInAirStandby);
  return sim;
}

constexpr std::uint8_t kControllerFlag = 0x28;  // ANGLE + THRUST + YAW_RATE, ground

// The thrust command that holds the default vehicle's weight (64.6 %).
double hover()
{
  return QuadrotorModel(calmConfig().vehicle).hoverThrustPercent();
}
}  // namespace

TEST(M100Autopilot, TakeoffWithoutAuthorityClimbsToOnePointTwoMetres)
{
  M100Sim sim(calmConfig());
  EXPECT_EQ(sim.autopilot().flightStatus(), FlightStatus::kOnGroundStandby);
  EXPECT_FALSE(sim.autopilot().hasAuthority());

  EXPECT_TRUE(sim.startTask(Task::kTakeoff).result);
  const std::vector<int> codes = advanceRecordingStatus(sim, 8.0);

  EXPECT_EQ(codes, (std::vector<int>{2, 3}));
  EXPECT_NEAR(state(sim).position_m.z(), 1.2, 0.05);
  // Nobody streams setpoints after the take-off: it keeps its height.
  sim.advance(5.0);
  EXPECT_NEAR(state(sim).position_m.z(), 1.2, 0.05);
}

TEST(M100Autopilot, TakeoffFinishesUnderAVerticalBiasThanksToTheIntegralAction)
{
  // Given a vertical force the autopilot's model does not know (a payload, 3 N either way: more
  // than the 0.5 N that a proportional-only climb-rate loop could absorb within the 3 cm
  // tolerance), when it takes off, then it still reaches IN_AIR_STANDBY at 1.2 m and holds it.
  for (const double bias_n : {-3.0, 3.0})
  {
    M100Sim::Config config = calmConfig();
    config.disturbance.constant_force_z_n = bias_n;
    M100Sim sim(config);
    EXPECT_TRUE(sim.startTask(Task::kTakeoff).result);
    const std::vector<int> codes = advanceRecordingStatus(sim, 10.0);
    EXPECT_EQ(codes, (std::vector<int>{2, 3})) << bias_n << " N";
    sim.advance(5.0);
    EXPECT_NEAR(state(sim).position_m.z(), 1.2, 0.05) << bias_n << " N";
  }
}

TEST(M100Autopilot, TakeoffWithEveryEffectOnReachesItsHeight)
{
  // The default vehicle: ground effect on the skids, payload bias, sagging battery, wind.
  M100Sim::Config config;
  config.vehicle.landed_base_height_m = 0.148;
  M100Sim sim(config);
  EXPECT_TRUE(sim.startTask(Task::kTakeoff).result);
  sim.advance(10.0);
  EXPECT_EQ(sim.autopilot().flightStatus(), FlightStatus::kInAirStandby);
  EXPECT_NEAR(state(sim).position_m.z() - 0.148, 1.2, 0.1);
}

TEST(M100Autopilot, LandingGoesThroughFinishingLandingBackToStandby)
{
  M100Sim sim = airborne();
  EXPECT_TRUE(sim.startTask(Task::kLand).result);
  const std::vector<int> codes = advanceRecordingStatus(sim, 6.0);
  EXPECT_EQ(codes, (std::vector<int>{4, 5, 1}));
  EXPECT_TRUE(state(sim).on_ground);
  EXPECT_FALSE(sim.autopilot().armed());
}

TEST(M100Autopilot, GoHomeReturnsAboveTheTakeoffPointAndLands)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.0, 0.15, hover(), 0.0, kControllerFlag), 2.0);  // drift away in +x
  ASSERT_GT(state(sim).position_m.x(), 1.0);
  EXPECT_TRUE(sim.startTask(Task::kGoHome).result);
  sim.advance(20.0);
  EXPECT_EQ(sim.autopilot().flightStatus(), FlightStatus::kOnGroundStandby);
  EXPECT_LT(state(sim).position_m.head<2>().norm(), 0.2);
}

TEST(M100Autopilot, TasksAreRefusedInTheWrongFlightStateWithTheReason)
{
  M100Sim sim(calmConfig());
  const Ack land = sim.startTask(Task::kLand);
  EXPECT_FALSE(land.result);
  EXPECT_EQ(land.code, AckCode::kNotInAir);
  EXPECT_EQ(sim.startTask(Task::kGoHome).code, AckCode::kNotInAir);
  EXPECT_TRUE(sim.setArmed(true).result);
  EXPECT_TRUE(sim.autopilot().armed());
  // A second take-off while the first one runs, still on the ground.
  const Ack first = sim.startTask(Task::kTakeoff);
  EXPECT_TRUE(first.result);
  EXPECT_EQ(first.code, AckCode::kOk);
  const Ack second = sim.startTask(Task::kTakeoff);
  EXPECT_FALSE(second.result);
  EXPECT_EQ(second.code, AckCode::kTaskRunning);
  M100Sim flying = airborne();
  const Ack takeoff = flying.startTask(Task::kTakeoff);
  EXPECT_FALSE(takeoff.result);
  EXPECT_EQ(takeoff.code, AckCode::kNotOnGround);
  const Ack disarm = flying.setArmed(false);  // no disarming in the air
  EXPECT_FALSE(disarm.result);
  EXPECT_EQ(disarm.code, AckCode::kNotOnGround);
}

TEST(M100Autopilot, SetpointsWithoutAuthorityAreIgnored)
{
  M100Sim sim = airborne();
  stream(sim, setpoint(0.3, 0.0, 60.0, 0.0, kControllerFlag), 1.0,
         SetpointOutcome::kIgnoredNoAuthority);
  EXPECT_NEAR(state(sim).roll_rad, 0.0, 1e-3);
  EXPECT_NEAR(state(sim).position_m.z(), 1.2, 0.05);

  sim.setControlAuthority(true);
  stream(sim, setpoint(0.3, 0.0, hover(), 0.0, kControllerFlag), 1.0);
  EXPECT_NEAR(state(sim).roll_rad, 0.3, 0.02);
}

TEST(M100Autopilot, SetpointsWaitForAnyRunningTask)
{
  M100Sim sim(calmConfig());
  sim.setControlAuthority(true);
  sim.startTask(Task::kTakeoff);
  EXPECT_EQ(sim.submitSetpoint(setpoint(0.3, 0.0, 60.0, 0.0, kControllerFlag)).outcome,
            SetpointOutcome::kIgnoredTaskRunning);
}

TEST(M100Autopilot, ControllerModeHoversAtTheHoverCommand)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.0, 0.0, hover(), 0.0, kControllerFlag), 10.0);
  EXPECT_NEAR(state(sim).position_m.z(), 1.2, 0.05);
  EXPECT_NEAR(state(sim).velocity_mps.norm(), 0.0, 0.02);
}

TEST(M100Autopilot, TheFlagDecidesWhatTheVerticalAxisMeans)
{
  // The same axes z = 0.5: a climb rate of 0.5 m/s with VERTICAL_VELOCITY, 0.5 % thrust
  // (a fall) with VERTICAL_THRUST.
  M100Sim velocity = airborne();
  velocity.setControlAuthority(true);
  stream(velocity, setpoint(0.0, 0.0, 0.5, 0.0, 0x08), 2.0);
  EXPECT_NEAR(state(velocity).velocity_mps.z(), 0.5, 0.05);

  M100Sim thrust = airborne();
  thrust.setControlAuthority(true);
  stream(thrust, setpoint(0.0, 0.0, 0.5, 0.0, 0x28), 0.3);
  EXPECT_LT(state(thrust).velocity_mps.z(), -1.5);
}

TEST(M100Autopilot, VerticalVelocityIsLimitedToFiveMetresPerSecond)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.0, 0.0, 12.0, 0.0, 0x08), 4.0);
  EXPECT_NEAR(state(sim).velocity_mps.z(), 5.0, 0.1);
}

TEST(M100Autopilot, VerticalPositionHoldsTheRequestedHeight)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.0, 0.0, 2.5, 0.0, 0x18), 8.0);
  EXPECT_NEAR(state(sim).position_m.z(), 2.5, 0.05);
}

TEST(M100Autopilot, GroundFrameAnglesTiltAboutMapAxesBodyFrameAnglesAboutBodyAxes)
{
  // Heading +y (yaw 90 deg): a positive pitch tilts towards +x map in GROUND frame and towards
  // the nose (+y map) in BODY frame.
  M100Sim::Config config = calmConfig();
  config.initial_yaw_rad = M_PI / 2.0;
  M100Sim ground = airborne(config);
  M100Sim body = airborne(config);
  ground.setControlAuthority(true);
  body.setControlAuthority(true);
  stream(ground, setpoint(0.0, 0.1, 0.0, 0.0, 0x08), 1.5);
  stream(body, setpoint(0.0, 0.1, 0.0, 0.0, 0x0A), 1.5);
  EXPECT_GT(state(ground).velocity_mps.x(), 0.5);
  EXPECT_NEAR(state(ground).velocity_mps.y(), 0.0, 0.05);
  EXPECT_GT(state(body).velocity_mps.y(), 0.5);
  EXPECT_NEAR(state(body).velocity_mps.x(), 0.0, 0.05);
}

TEST(M100Autopilot, VelocityModeTracksTheVelocityOnTheSimulatorsTrueVelocity)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.5, -0.3, 0.0, 0.0, 0x48), 5.0);
  EXPECT_NEAR(state(sim).velocity_mps.x(), 0.5, 0.03);
  EXPECT_NEAR(state(sim).velocity_mps.y(), -0.3, 0.03);
  EXPECT_NEAR(state(sim).position_m.z(), 1.2, 0.05);
}

TEST(M100Autopilot, YawAngleModeTurnsToTheHeading)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.0, 0.0, 0.0, 1.0, 0x00), 5.0);
  EXPECT_NEAR(state(sim).yaw_rad, 1.0, 0.01);
}

TEST(M100Autopilot, UnsupportedModeIsRefusedAndDoesNotMoveTheVehicle)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  const SetpointResult result = sim.submitSetpoint(setpoint(3.0, 0.0, 0.0, 0.0, 0x80));
  EXPECT_EQ(result.outcome, SetpointOutcome::kRefused);
  EXPECT_FALSE(result.reason.empty());
  stream(sim, setpoint(3.0, 0.0, 0.0, 0.0, 0x80), 2.0, SetpointOutcome::kRefused);
  EXPECT_LT(state(sim).position_m.head<2>().norm(), 0.02);
  EXPECT_EQ(sim.submitSetpoint(setpoint(NAN, 0.0, hover(), 0.0, kControllerFlag)).outcome,
            SetpointOutcome::kRefused);
}

TEST(M100Autopilot, CommandTakesEffectAfterTheConfiguredLatency)
{
  M100Sim::Config config = calmConfig();
  config.autopilot.command_latency_s = 0.05;
  M100Sim sim = airborne(config);
  sim.setControlAuthority(true);
  sim.submitSetpoint(setpoint(0.3, 0.0, hover(), 0.0, kControllerFlag));
  sim.advance(0.045);
  EXPECT_NEAR(state(sim).roll_rad, 0.0, 1e-6);
  sim.advance(0.015);
  EXPECT_GT(state(sim).roll_rad, 0.0005);  // the second-order loop starts with zero slope
}

TEST(M100Autopilot, StoppedStreamLevelsTheVehicleAndNobodyHoldsItsPosition)
{
  M100Sim sim = airborne();
  sim.setControlAuthority(true);
  stream(sim, setpoint(0.0, 0.2, hover(), 0.0, kControllerFlag), 1.5);
  const double speed_before = state(sim).velocity_mps.head<2>().norm();
  ASSERT_GT(speed_before, 1.0);
  EXPECT_TRUE(sim.autopilot().streamActive(sim.time()));

  // Within a few commands' worth of silence the last command still runs ...
  sim.advance(0.04);
  EXPECT_NEAR(state(sim).pitch_rad, 0.2, 0.02);
  // ... after the stream timeout the vehicle levels and holds its height only.
  sim.advance(1.5);
  EXPECT_FALSE(sim.autopilot().streamActive(sim.time()));
  EXPECT_NEAR(state(sim).pitch_rad, 0.0, 0.005);
  EXPECT_NEAR(state(sim).roll_rad, 0.0, 0.005);
  EXPECT_NEAR(state(sim).velocity_mps.z(), 0.0, 0.05);
  EXPECT_GT(state(sim).velocity_mps.head<2>().norm(), 0.5 * speed_before);
}

TEST(M100Autopilot, BatteryDrainsFasterInFlightThanOnTheGround)
{
  M100Sim ground(calmConfig());
  ground.advance(60.0);
  M100Sim flying = airborne();
  const double before = flying.battery().charge_ah();
  flying.advance(60.0);
  const double used_flying = before - flying.battery().charge_ah();
  const double used_ground = ground.battery().config().capacity_ah - ground.battery().charge_ah();
  EXPECT_GT(used_flying, 10.0 * used_ground);
  // Hover current near 16 A: 60 s use about 0.27 Ah.
  EXPECT_NEAR(used_flying, 16.0 / 60.0, 0.03);
}

TEST(M100Autopilot, DefaultDisturbancesPushTheVehicleAround)
{
  M100Sim sim = airborne(M100Sim::Config());
  sim.advance(30.0);
  // With nobody holding its position the constant force and the wind make it drift.
  EXPECT_GT((state(sim).position_m.head<2>()).norm(), 0.5);
}

TEST(M100Autopilot, SameSeedSameFlight)
{
  M100Sim a = airborne(M100Sim::Config());
  M100Sim b = airborne(M100Sim::Config());
  a.advance(10.0);
  b.advance(10.0);
  EXPECT_EQ(state(a).position_m, state(b).position_m);
}

TEST(M100Sim, ConfigValidationNamesTheGroupAndField)
{
  M100Sim::Config config;
  EXPECT_EQ(validate(config), "");
  config.vehicle.mass_kg = -1.0;
  EXPECT_EQ(validate(config).rfind("vehicle/mass_kg", 0), 0u) << validate(config);
  config = M100Sim::Config();
  config.physics_rate_hz = 100.0;
  EXPECT_EQ(validate(config).rfind("physics_rate_hz", 0), 0u) << validate(config);
}

}  // namespace sim
}  // namespace surface_teleop
