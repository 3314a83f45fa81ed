// Vehicle dynamics of the simulated M100: thrust curve and sag, second-order attitude response,
// motor saturation, drag, ground effect, limits, floor.
#include "surface_teleop/sim/quadrotor_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace surface_teleop
{
namespace sim
{
namespace
{
constexpr double kDt = 1.0 / 400.0;

QuadrotorModel hoveringAt(double height_m,
                          const QuadrotorModel::Config& config = QuadrotorModel::Config())
{
  QuadrotorModel model(config);
  QuadrotorModel::State state = model.state();
  state.position_m.z() = height_m;
  state.thrust_n = config.mass_kg * config.gravity_mps2;
  state.on_ground = false;
  model.setState(state);
  return model;
}

void run(QuadrotorModel& model, const AttitudeThrustCommand& command, double duration_s)
{
  for (int i = 0; i < std::lround(duration_s / kDt); ++i)
    model.step(command, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kDt);
}

AttitudeThrustCommand hoverCommand()
{
  AttitudeThrustCommand command;
  command.thrust_percent = QuadrotorModel(QuadrotorModel::Config()).hoverThrustPercent();
  return command;
}

// Runs a step of `target_rad` on one axis and returns the response sampled at every step.
std::vector<double> attitudeStep(double target_rad, bool roll, const QuadrotorModel::Config& c)
{
  QuadrotorModel model = hoveringAt(50.0, c);
  AttitudeThrustCommand command = hoverCommand();
  (roll ? command.roll_rad : command.pitch_rad) = target_rad;
  std::vector<double> response;
  for (int i = 0; i < 800; ++i)
  {
    model.step(command, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kDt);
    response.push_back(roll ? model.state().roll_rad : model.state().pitch_rad);
  }
  return response;
}
}  // namespace

TEST(QuadrotorModel, DefaultVehicleHoversAtTheCommandOfItsThrustCurve)
{
  // Given the default 3.4 kg M100 with 80 N at full command and thrust ~ command^2, the hover
  // command is sqrt(3.4 * 9.81 / 80) = 64.6 %, not the 41.7 % a linear thrust would need.
  const QuadrotorModel::Config c;
  EXPECT_NEAR(QuadrotorModel(c).hoverThrustPercent(), 100.0 * std::sqrt(3.4 * 9.81 / 80.0), 1e-9);

  // When it holds that command for 20 s high above the floor, then its altitude does not move.
  QuadrotorModel model = hoveringAt(20.0);
  run(model, hoverCommand(), 20.0);
  EXPECT_NEAR(model.state().position_m.z(), 20.0, 0.02);
  EXPECT_NEAR(model.state().velocity_mps.norm(), 0.0, 2e-3);
}

TEST(QuadrotorModel, ThrustAtHalfTheCommandIsAQuarterNotAHalf)
{
  QuadrotorModel::Config c;
  const QuadrotorModel quadratic(c);
  EXPECT_NEAR(quadratic.thrustAtCommand(50.0), 0.25 * c.max_thrust_n, 1e-9);
  EXPECT_NEAR(quadratic.thrustAtCommand(100.0), c.max_thrust_n, 1e-9);
  // The inverse the autopilot uses gives the command back.
  EXPECT_NEAR(commandForThrustFraction(0.25, 1.0), 50.0, 1e-9);
  EXPECT_NEAR(commandForThrustFraction(0.3, 0.6), 100.0 * (std::sqrt(0.16 + 0.72) - 0.4) / 1.2,
              1e-9);
  c.thrust_curve_quadratic_share = 0.0;
  EXPECT_NEAR(QuadrotorModel(c).thrustAtCommand(50.0), 0.5 * c.max_thrust_n, 1e-9);
  EXPECT_NEAR(commandForThrustFraction(0.5, 0.0), 50.0, 1e-9);
}

TEST(QuadrotorModel, MotorsSaturateAtFullCommand)
{
  // Given a command beyond 100 %, when the rotors spin up, then the thrust stops at max_thrust_n.
  QuadrotorModel model = hoveringAt(50.0);
  AttitudeThrustCommand command = hoverCommand();
  command.thrust_percent = 130.0;
  run(model, command, 0.5);
  EXPECT_NEAR(model.state().thrust_n, model.config().max_thrust_n, 1e-4);
}

TEST(QuadrotorModel, ThrustSagsWithTheSquareOfTheBatteryVoltage)
{
  // Given the hover command on a battery sagged from 25.2 V to 22.8 V, then the thrust settles
  // at (22.8 / 25.2)^2 = 82 % of the weight and the vehicle sinks.
  QuadrotorModel model = hoveringAt(50.0);
  model.setSupplyVoltageRatio(22.8 / 25.2);
  run(model, hoverCommand(), 1.0);
  const double weight = model.config().mass_kg * model.config().gravity_mps2;
  EXPECT_NEAR(model.state().thrust_n / weight, std::pow(22.8 / 25.2, 2.0), 1e-3);
  EXPECT_LT(model.state().velocity_mps.z(), -1.0);
}

TEST(QuadrotorModel, GroundEffectRaisesTheThrustNearTheFloor)
{
  QuadrotorModel::Config c;
  c.landed_base_height_m = 0.148;
  // Cheeseman-Bennett: R = 0.165 m, rotors 0.05 m above base_link. On the skids the rotors are
  // 0.198 m up: factor 1 / (1 - (0.165 / 0.792)^2) = 1.045; at 2 m it is under 0.1 %.
  QuadrotorModel landed(c);
  EXPECT_NEAR(landed.groundEffectFactor(), 1.0 / (1.0 - std::pow(0.165 / (4 * 0.198), 2)), 1e-9);
  EXPECT_LT(hoveringAt(2.0, c).groundEffectFactor(), 1.001);
  // The free-air hover command lifts a vehicle whose skids are 5 cm above the floor.
  QuadrotorModel low = hoveringAt(0.2, c);
  run(low, hoverCommand(), 0.5);
  EXPECT_GT(low.state().velocity_mps.z(), 0.05);
  c.ground_effect_rotor_radius_m = 0.0;
  EXPECT_EQ(QuadrotorModel(c).groundEffectFactor(), 1.0);
}

TEST(QuadrotorModel, DragGrowsFasterThanTheAirspeed)
{
  // A level vehicle in a steady wind: the drag's acceleration at 2 m/s is more than twice the
  // one at 1 m/s (linear rotor drag plus quadratic frame drag).
  const auto drag_acceleration = [](double wind_mps)
  {
    QuadrotorModel model = hoveringAt(50.0);
    model.step(hoverCommand(), Eigen::Vector3d::Zero(), Eigen::Vector3d(wind_mps, 0.0, 0.0), kDt);
    return model.state().acceleration_mps2.x();
  };
  const QuadrotorModel::Config c;
  EXPECT_NEAR(drag_acceleration(1.0),
              (c.linear_drag_xy_n_s_per_m + c.quadratic_drag_xy_n_s2_per_m2) / c.mass_kg, 1e-6);
  EXPECT_GT(drag_acceleration(2.0), 2.0 * drag_acceleration(1.0) * 1.1);
}

TEST(QuadrotorModel, AttitudeIsSecondOrderWithItsOwnTimeConstantPerAxis)
{
  const QuadrotorModel::Config c;  // roll 0.22 s, pitch 0.26 s, damping 0.7
  for (const bool roll : {true, false})
  {
    const double tau = roll ? c.roll_time_constant_s : c.pitch_time_constant_s;
    const std::vector<double> y = attitudeStep(0.2, roll, c);
    // Overshoot of a second-order step with zeta 0.7: exp(-pi zeta / sqrt(1 - zeta^2)) = 4.6 %.
    const double peak = *std::max_element(y.begin(), y.end());
    EXPECT_NEAR(peak / 0.2 - 1.0, 0.046, 0.005) << (roll ? "roll" : "pitch");
    // Mean delay (the area between the step and the response over the step) is tau, as for a
    // first-order lag of time constant tau.
    double area_s = 0.0;
    for (const double v : y)
      area_s += (1.0 - v / 0.2) * kDt;
    EXPECT_NEAR(area_s, tau, 0.01) << (roll ? "roll" : "pitch");
    // A first-order lag would not have left zero yet after one step's worth of slope.
    EXPECT_LT(y[3], 0.2 * (1.0 - std::exp(-4 * kDt / tau)) * 0.5);
  }
  // The pitch axis (0.26 s) is slower than the roll axis (0.22 s): half-way later.
  const std::vector<double> r = attitudeStep(0.2, true, c);
  const std::vector<double> p = attitudeStep(0.2, false, c);
  const auto half = [](const std::vector<double>& y)
  { return std::find_if(y.begin(), y.end(), [](double v) { return v >= 0.1; }) - y.begin(); };
  EXPECT_NEAR(double(half(p)) / half(r), 0.26 / 0.22, 0.03);
}

TEST(QuadrotorModel, TiltRateIsLimitedAtThreeHundredDegreesPerSecond)
{
  QuadrotorModel::Config c;
  c.roll_time_constant_s = 0.05;  // a fast loop asked for a large step hits the limit
  QuadrotorModel model = hoveringAt(50.0, c);
  AttitudeThrustCommand command = hoverCommand();
  command.roll_rad = 0.6;
  double max_rate = 0.0;
  for (int i = 0; i < 400; ++i)
  {
    model.step(command, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kDt);
    max_rate = std::max(max_rate, model.state().roll_rate_rad_s);
  }
  EXPECT_NEAR(max_rate, 300.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(model.state().roll_rad, 0.6, 0.01);
}

TEST(QuadrotorModel, MoreThrustClimbsLessThrustSinks)
{
  QuadrotorModel up = hoveringAt(2.0);
  QuadrotorModel down = hoveringAt(2.0);
  AttitudeThrustCommand command = hoverCommand();
  command.thrust_percent += 4.0;
  run(up, command, 1.0);
  command.thrust_percent -= 8.0;
  run(down, command, 1.0);
  EXPECT_GT(up.state().velocity_mps.z(), 0.5);
  EXPECT_LT(down.state().velocity_mps.z(), -0.5);
}

TEST(QuadrotorModel, PositiveRollMovesRightPositivePitchMovesForward)
{
  // FLU body at yaw 0 in ENU: right is -y, forward is +x.
  QuadrotorModel rolled = hoveringAt(2.0);
  QuadrotorModel pitched = hoveringAt(2.0);
  AttitudeThrustCommand command = hoverCommand();
  command.roll_rad = 0.1;
  run(rolled, command, 1.0);
  command.roll_rad = 0.0;
  command.pitch_rad = 0.1;
  run(pitched, command, 1.0);
  EXPECT_LT(rolled.state().velocity_mps.y(), -0.3);
  EXPECT_GT(pitched.state().velocity_mps.x(), 0.3);
}

TEST(QuadrotorModel, TiltIsClampedAtThirtyFiveDegrees)
{
  QuadrotorModel model = hoveringAt(50.0);
  AttitudeThrustCommand command = hoverCommand();
  command.roll_rad = 1.2;
  command.pitch_rad = -1.2;
  run(model, command, 2.0);
  const double limit = 35.0 * M_PI / 180.0;
  EXPECT_NEAR(model.state().roll_rad, limit, 1e-3);
  EXPECT_NEAR(model.state().pitch_rad, -limit, 1e-3);
}

TEST(QuadrotorModel, YawRateTracksItsSetpointUpToHundredFiftyDegreesPerSecond)
{
  QuadrotorModel model = hoveringAt(2.0);
  AttitudeThrustCommand command = hoverCommand();
  command.yaw_rate_rad_s = 0.5;
  run(model, command, 1.0);
  EXPECT_NEAR(model.state().yaw_rate_rad_s, 0.5, 1e-3);
  command.yaw_rate_rad_s = 10.0;
  run(model, command, 1.0);
  EXPECT_NEAR(model.state().yaw_rate_rad_s, 150.0 * M_PI / 180.0, 1e-3);
}

TEST(QuadrotorModel, FloorCarriesTheVehicleUntilThrustExceedsItsWeight)
{
  QuadrotorModel::Config c;
  c.ground_effect_rotor_radius_m = 0.0;  // the floor's own test: no ground effect
  QuadrotorModel model{c};
  AttitudeThrustCommand command;
  command.thrust_percent = hoverCommand().thrust_percent - 5.0;
  command.roll_rad = 0.3;  // ignored on the legs
  run(model, command, 2.0);
  EXPECT_TRUE(model.state().on_ground);
  EXPECT_EQ(model.state().position_m.z(), 0.0);
  EXPECT_EQ(model.state().roll_rad, 0.0);

  command.thrust_percent = hoverCommand().thrust_percent + 5.0;
  command.roll_rad = 0.0;
  run(model, command, 1.0);
  EXPECT_FALSE(model.state().on_ground);
  EXPECT_GT(model.state().position_m.z(), 0.1);
}

TEST(QuadrotorModel, AccelerometerReadsPlusGWhenLevelAndStill)
{
  QuadrotorModel model = hoveringAt(50.0);
  run(model, hoverCommand(), 1.0);
  const Eigen::Vector3d f = model.specificForceBody();
  EXPECT_NEAR(f.z(), 9.81, 1e-3);
  EXPECT_NEAR(f.head<2>().norm(), 0.0, 1e-6);
}

TEST(QuadrotorModel, ConfigValidationNamesTheBadField)
{
  QuadrotorModel::Config config;
  EXPECT_EQ(validate(config), "");
  config.max_thrust_n = 20.0;  // below the weight
  EXPECT_NE(validate(config).find("max_thrust_n"), std::string::npos);
  config = QuadrotorModel::Config();
  config.pitch_time_constant_s = 0.0;
  EXPECT_NE(validate(config).find("pitch_time_constant_s"), std::string::npos);
  config = QuadrotorModel::Config();
  config.thrust_curve_quadratic_share = 1.5;
  EXPECT_NE(validate(config).find("thrust_curve_quadratic_share"), std::string::npos);
  config = QuadrotorModel::Config();
  config.ground_effect_rotor_radius_m = -0.1;
  EXPECT_NE(validate(config).find("ground_effect_rotor_radius_m"), std::string::npos);
  config = QuadrotorModel::Config();
  config.attitude_damping_ratio = NAN;
  EXPECT_NE(validate(config).find("attitude_damping_ratio"), std::string::npos);
}

}  // namespace sim
}  // namespace surface_teleop
