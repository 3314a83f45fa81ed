// One of the paper's missions flown in-process, without ROS: the simulated M100 (sim core),
// the ground-truth localization stand-in (its noise and latency), the surface controller
// (control core) and the scripted operator of config/scenarios/*.yaml, wired as the ROS
// graph of launch/sim.launch wires them, stepped as fast as the CPU allows. The metrics are
// the flight report's (scripts/flight_report.py) on the same mission window. Not
// thread-safe; separate instances are independent.
#pragma once

#include "surface_teleop/control/surface_controller.h"
#include "surface_teleop/sim/m100_sim.h"
#include "surface_teleop/sim/odometry_noise_model.h"

#include <string>
#include <vector>

namespace surface_teleop
{
namespace robustness
{
// A scenario of the scripted operator (doc/scenarios.md), with the take-off pose.
struct ScenarioSegment
{
  std::string label;
  double duration_s = 0.0;
  double v2_mps = 0.0;
  double v3_mps = 0.0;
  double yaw_rate_radps = 0.0;
  bool enable = true;
  control::OrientationMode orientation_mode = control::OrientationMode::kAutomatic;
};

struct Scenario
{
  std::string name;
  control::StickMapping mapping = control::StickMapping::kVerticalSurface;
  control::OrientationMode orientation_mode = control::OrientationMode::kAutomatic;
  double settle_s = 3.0;
  std::vector<ScenarioSegment> segments;
  double initial_x_m = 0.0;
  double initial_y_m = 0.0;
  double initial_z_m = 0.0;
  double initial_yaw_rad = 0.0;
};

// Reads config/scenarios/<name>.yaml (the scripted operator's format); throws
// std::runtime_error naming the file and the key when it is malformed.
Scenario loadScenario(const std::string& path);
// Reads config/surfaces/<name>.yaml; throws std::runtime_error naming the file and the key.
control::SurfaceSpec loadSurface(const std::string& path);

struct MissionSetup
{
  sim::M100Sim::Config sim;
  control::ControllerConfig controller;
  sim::OdometryNoiseModel::Config localization;
  double operator_rate_hz = 50.0;  // the scripted operator's command rate
  double flight_status_rate_hz = 50.0;
  double timeout_s = 120.0;  // take-off and approach must each end within this
};

struct MissionResult
{
  bool completed = false;  // take-off, approach, every segment and the landing ran
  std::string failure;     // why not, when not completed
  double mission_time_s = 0.0;
  // Distance from the true position to the surface over the mission window (the segments).
  double under_5cm = 0.0;
  double under_10cm = 0.0;
  double max_distance_m = 0.0;
  int fence_activations = 0;
  int transitions = 0;  // tunnel sub-plane switches
  double max_transition_overshoot_m = 0.0;
};

// Flies the whole mission: take-off, engage, settle, the segments, landing. The sim's
// initial pose is the scenario's.
MissionResult flyMission(const Scenario& scenario, const control::SurfaceSpec& surface,
                         MissionSetup setup);

}  // namespace robustness
}  // namespace surface_teleop
