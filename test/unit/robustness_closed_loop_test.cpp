// The in-process closed loop (sim core + controller core + scripted operator) flies the paper's
// missions as the ROS graph does, and a few draws of the robustness bench reach the p5 targets.
#include "surface_teleop/robustness/closed_loop_mission.h"

#include <gtest/gtest.h>

#include <string>

namespace surface_teleop
{
namespace robustness
{
namespace
{
const std::string kConfig = std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/";

MissionResult fly(const std::string& mission, MissionSetup setup = MissionSetup())
{
  setup.sim.vehicle.landed_base_height_m = 0.148;  // config/m100_sim.yaml
  return flyMission(loadScenario(kConfig + "scenarios/" + mission + ".yaml"),
                    loadSurface(kConfig + "surfaces/" + mission + ".yaml"), setup);
}
}  // namespace

TEST(ClosedLoopMission, ScenarioAndSurfaceFilesAreRead)
{
  const Scenario cylinder = loadScenario(kConfig + "scenarios/cylinder.yaml");
  EXPECT_EQ(cylinder.name, "cylinder");
  EXPECT_EQ(cylinder.initial_x_m, -7.0);
  EXPECT_EQ(cylinder.segments.size(), 12u);
  EXPECT_EQ(cylinder.segments[0].v2_mps, 0.5);
  const control::SurfaceSpec tunnel = loadSurface(kConfig + "surfaces/tunnel.yaml");
  EXPECT_EQ(tunnel.type, control::SurfaceType::kTunnel);
  EXPECT_EQ(tunnel.width_bottom_m, 8.0);
  EXPECT_THROW(loadScenario(kConfig + "surfaces/tunnel.yaml"), std::runtime_error);
  EXPECT_THROW(loadSurface("/nonexistent.yaml"), std::runtime_error);
}

TEST(ClosedLoopMission, EachMissionFliesToTheEndOnTheDefaultVehicle)
{
  // The default (harder) M100 of config/m100_sim.yaml, ground-truth localization, the default
  // controller (state prediction on): issue 10's mission targets, 95 % (tunnel 90 %) under 5 cm
  // and all the time under 10 cm.
  for (const std::string mission : {"cylinder", "plane", "tunnel"})
  {
    const MissionResult r = fly(mission);
    ASSERT_TRUE(r.completed) << mission << ": " << r.failure;
    EXPECT_GT(r.mission_time_s, 100.0) << mission;
    EXPECT_GE(r.under_5cm, mission == "tunnel" ? 0.90 : 0.95) << mission;
    EXPECT_GE(r.under_10cm, 1.0) << mission;
    EXPECT_LT(r.max_distance_m, 0.10) << mission;
    if (mission == "tunnel")
    {
      EXPECT_GE(r.transitions, 2);
      EXPECT_LT(r.max_transition_overshoot_m, 0.10);
    }
    else
      EXPECT_GE(r.fence_activations, 2) << mission;
  }
}

TEST(ClosedLoopMission, ThePredictionKeepsALateOrSlowVehicleOnTheSurface)
{
  // Two corners of the robustness bench's draw: 100 ms command latency, and 0.35 s attitude
  // time constants (the controller models 60 ms and 0.24 s). Without the prediction and with
  // the paper's gains the approach limit-cycles and never captures the surface at 100 ms; with
  // it the cylinder flies to the end within 10 cm. (Both at once still limit-cycle:
  // doc/benchmarks.md, "Robustness".)
  MissionSetup late;
  late.sim.autopilot.command_latency_s = 0.10;
  MissionSetup slow;
  slow.sim.vehicle.roll_time_constant_s = 0.35;
  slow.sim.vehicle.pitch_time_constant_s = 0.35;
  for (const MissionSetup& setup : {late, slow})
  {
    const MissionResult r = fly("cylinder", setup);
    ASSERT_TRUE(r.completed) << r.failure;
    EXPECT_GE(r.under_5cm, 0.90);
    EXPECT_GE(r.under_10cm, 0.99);
  }

  MissionSetup before = late;
  before.controller.prediction.enabled = false;
  before.controller.feedback.kp_horizontal = 2.0;
  before.controller.feedback.kd_horizontal = 2.8;
  before.timeout_s = 60.0;
  const MissionResult r = fly("cylinder", before);
  EXPECT_FALSE(r.completed) << "without the prediction: " << r.under_5cm << " under 5 cm";
}

}  // namespace robustness
}  // namespace surface_teleop
