// Time of one controller step (projection, edge filter, feedback, yaw, attitude) per surface
// type, with the measured attitude (the attitude-aided observer and the response
// identification run), and once without the identification. Target (issue 2): under 5
// microseconds per step on the NUC-class machine; the identification alone is well above it.
#include "surface_teleop/control/surface_controller.h"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace surface_teleop::control;

namespace
{
SurfaceSpec spec(SurfaceType type)
{
  SurfaceSpec s;
  s.type = type;
  switch (type)
  {
    case SurfaceType::kCylinder:
      s.point = Eigen::Vector3d(0.0, 0.0, 1.0);
      s.radius_m = 4.5;
      s.height_m = 7.0;
      break;
    case SurfaceType::kPlane:
      s.point = Eigen::Vector3d(0.0, 4.5, 3.5);
      s.u1 = Eigen::Vector3d::UnitX();
      s.u2 = Eigen::Vector3d::UnitZ();
      s.width1_m = 19.0;
      s.width2_m = 5.0;
      break;
    case SurfaceType::kTunnel:
      s.point = Eigen::Vector3d::Zero();
      s.u_axis = Eigen::Vector3d::UnitX();
      s.length_m = 16.5;
      s.height_m = 3.0;
      s.width_bottom_m = 8.0;
      s.width_top_m = 5.0;
      break;
  }
  return s;
}

// With `identify` false the controller's response identification is off (the measured attitude
// still feeds the attitude-aided observer): its cost is the difference.
void controllerStep(benchmark::State& bench, SurfaceType type, bool identify)
{
  ControllerConfig config;
  config.prediction.identification.enabled = identify;
  SurfaceController controller(config);
  controller.setSurface(spec(type), nullptr);
  VehicleState state;
  state.position = Eigen::Vector3d(4.6, 0.3, 3.1);
  controller.takeoffStarted(0.0);
  controller.onFlightStatus(FlightStatus::kInAirStandby, 0.0);
  controller.update(state, 0.01);
  controller.requestEngage(nullptr);
  // Force tele-operation: fly the approach on the exact reference.
  for (int k = 0; k < 20000 && controller.state() != MissionState::kHold; ++k)
  {
    const ControlOutput out = controller.update(state, 0.01);
    state.position = out.xi_des;
    state.stamp_s += 0.01;
  }
  OperatorCommand command;
  command.enable = true;
  command.v2_mps = 0.4;
  command.v3_mps = 0.2;
  command.orientation_mode = static_cast<int>(OrientationMode::kAutomatic);
  std::uint32_t sequence = 0;
  double sum = 0.0;
  for (auto _ : bench)
  {
    command.sequence = ++sequence;
    controller.onOperatorCommand(command, state.stamp_s, nullptr);
    const ControlOutput out = controller.update(state, 0.01);
    state.position += 1e-4 * Eigen::Vector3d(std::sin(state.stamp_s), 0.0, 0.0);
    // A measured attitude that moves, so the attitude-aided observer and the identification run.
    state.thrust_axis =
        Eigen::Vector3d(0.02 * std::sin(state.stamp_s), 0.02 * std::cos(state.stamp_s), 1.0)
            .normalized();
    state.stamp_s += 0.01;
    sum += out.attitude.thrust_percent;
    benchmark::DoNotOptimize(sum);
  }
  if (controller.state() != MissionState::kTeleop)
    bench.SkipWithError("controller is not tele-operating: the benchmark measures the wrong path");
  bench.counters["target_us"] = 5.0;
}

}  // namespace

BENCHMARK_CAPTURE(controllerStep, cylinder, SurfaceType::kCylinder, true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(controllerStep, plane, SurfaceType::kPlane, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(controllerStep, tunnel, SurfaceType::kTunnel, true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(controllerStep, cylinder_without_identification, SurfaceType::kCylinder, false)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
