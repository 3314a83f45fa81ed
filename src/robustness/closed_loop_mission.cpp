#include "surface_teleop/robustness/closed_loop_mission.h"

#include "surface_teleop/evaluation/reference_surface.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surface_teleop
{
namespace robustness
{
namespace
{
// The controller's setpoints: roll, pitch (body), thrust, yaw rate (ARCHITECTURE.md section 5).
constexpr std::uint8_t kFlagAngleThrustYawRateBody = 0x2A;
constexpr double kGroundTruthRateHz = 100.0;  // /sim/ground_truth/odometry, config/m100_sim.yaml
constexpr double kLandingWaitS = 2.0;         // zero input before landing (scripted_operator)
constexpr double kFenceGapS = 0.5;            // flight_report.py's rising_edges()

YAML::Node child(const YAML::Node& node, const std::string& key, const std::string& where)
{
  const YAML::Node value = node[key];
  if (!value)
    throw std::runtime_error(where + ": missing key '" + key + "'");
  return value;
}

double number(const YAML::Node& node, const std::string& key, const std::string& where,
              double fallback)
{
  const YAML::Node value = node[key];
  if (!value)
    return fallback;
  try
  {
    const double x = value.as<double>();
    if (!std::isfinite(x))
      throw std::runtime_error(where + "/" + key + " must be finite");
    return x;
  }
  catch (const YAML::Exception&)
  {
    throw std::runtime_error(where + "/" + key + " must be a number");
  }
}

control::OrientationMode orientation(const std::string& name, const std::string& where)
{
  if (name == "automatic")
    return control::OrientationMode::kAutomatic;
  if (name == "absolute")
    return control::OrientationMode::kAbsolute;
  throw std::runtime_error(where + " must be absolute or automatic (got '" + name + "')");
}

YAML::Node loadFile(const std::string& path)
{
  try
  {
    return YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error(path + ": " + e.what());
  }
}

// What the evaluator records at the ground-truth rate.
struct Sample
{
  double t_s;
  double distance_m;
  int subplane;
  bool fence;
};

enum class OperatorPhase
{
  kWaitOdometry,
  kTakeoff,
  kApproach,
  kSettle,
  kSegments,
  kBeforeLanding,
  kLanding,
  kDone
};
}  // namespace

Scenario loadScenario(const std::string& path)
{
  const YAML::Node root = loadFile(path);
  Scenario s;
  if (const YAML::Node pose = root["initial_pose"])
  {
    s.initial_x_m = number(pose, "x", path + ": initial_pose", 0.0);
    s.initial_y_m = number(pose, "y", path + ": initial_pose", 0.0);
    s.initial_z_m = number(pose, "z", path + ": initial_pose", 0.0);
    s.initial_yaw_rad = number(pose, "yaw", path + ": initial_pose", 0.0);
  }
  const std::string where = path + ": scenario";
  const YAML::Node scenario = child(root, "scenario", path);
  s.name = scenario["name"] ? scenario["name"].as<std::string>() : "unnamed";
  const std::string mapping =
      scenario["mapping"] ? scenario["mapping"].as<std::string>() : "vertical_surface";
  if (mapping == "tunnel")
    s.mapping = control::StickMapping::kTunnel;
  else if (mapping != "vertical_surface")
    throw std::runtime_error(where + "/mapping must be vertical_surface or tunnel");
  s.orientation_mode = orientation(
      scenario["orientation_mode"] ? scenario["orientation_mode"].as<std::string>() : "automatic",
      where + "/orientation_mode");
  s.settle_s = number(scenario, "settle_s", where, 3.0);
  const YAML::Node segments = child(scenario, "segments", where);
  if (!segments.IsSequence() || segments.size() == 0)
    throw std::runtime_error(where + "/segments must be a non-empty list");
  for (std::size_t i = 0; i < segments.size(); ++i)
  {
    const std::string at = where + "/segments[" + std::to_string(i) + "]";
    const YAML::Node n = segments[i];
    ScenarioSegment seg;
    seg.label = n["label"] ? n["label"].as<std::string>() : "segment " + std::to_string(i);
    seg.duration_s = number(n, "duration_s", at, 0.0);
    if (!(seg.duration_s > 0.0))
      throw std::runtime_error(at + "/duration_s must be positive");
    seg.v2_mps = number(n, "v2", at, 0.0);
    seg.v3_mps = number(n, "v3", at, 0.0);
    seg.yaw_rate_radps = number(n, "yaw_rate", at, 0.0);
    seg.enable = n["enable"] ? n["enable"].as<bool>() : true;
    seg.orientation_mode =
        n["orientation_mode"]
            ? orientation(n["orientation_mode"].as<std::string>(), at + "/orientation_mode")
            : s.orientation_mode;
    s.segments.push_back(seg);
  }
  return s;
}

namespace
{
evaluation::SurfaceDescription describe(const control::SurfaceSpec& s)
{
  evaluation::SurfaceDescription d;
  d.type = s.type == control::SurfaceType::kCylinder ? "cylinder"
           : s.type == control::SurfaceType::kPlane  ? "plane"
                                                     : "tunnel";
  d.point = s.point;
  d.radius_m = s.radius_m;
  d.height_m = s.height_m;
  d.u1 = s.u1;
  d.u2 = s.u2;
  d.width1_m = s.width1_m;
  d.width2_m = s.width2_m;
  d.u_axis = s.u_axis;
  d.length_m = s.length_m;
  d.width_bottom_m = s.width_bottom_m;
  d.width_top_m = s.width_top_m;
  return d;
}
}  // namespace

control::SurfaceSpec loadSurface(const std::string& path)
{
  // flight_evaluator's parser (it names the file and the key); the controller's check on top.
  evaluation::SurfaceDescription d;
  try
  {
    d = evaluation::loadSurfaceFile(path);
  }
  catch (const std::invalid_argument& e)
  {
    throw std::runtime_error(e.what());
  }
  control::SurfaceSpec s;
  s.type = d.type == "cylinder" ? control::SurfaceType::kCylinder
           : d.type == "plane"  ? control::SurfaceType::kPlane
                                : control::SurfaceType::kTunnel;
  s.point = d.point;
  s.radius_m = d.radius_m;
  s.height_m = d.height_m;
  s.u1 = d.u1;
  s.u2 = d.u2;
  s.width1_m = d.width1_m;
  s.width2_m = d.width2_m;
  s.u_axis = d.u_axis;
  s.length_m = d.length_m;
  s.width_bottom_m = d.width_bottom_m;
  s.width_top_m = d.width_top_m;
  const std::string why = control::validate(s);
  if (!why.empty())
    throw std::runtime_error(path + ": surface: " + why);
  return s;
}

MissionResult flyMission(const Scenario& scenario, const control::SurfaceSpec& surface,
                         MissionSetup setup)
{
  setup.sim.initial_x_m = scenario.initial_x_m;
  setup.sim.initial_y_m = scenario.initial_y_m;
  setup.sim.initial_z_m = scenario.initial_z_m;
  setup.sim.initial_yaw_rad = scenario.initial_yaw_rad;
  sim::M100Sim sim(setup.sim);
  sim::OdometryNoiseModel localization(setup.localization);
  control::SurfaceController controller(setup.controller);
  std::string reason;
  if (!controller.setSurface(surface, &reason))
    return MissionResult{false, reason};
  // flight_evaluator's own geometry, written apart from the controller's: the bench does not
  // grade the controller with its own distance.
  const evaluation::ReferenceSurface evaluator_surface(describe(surface));

  MissionResult result;
  std::vector<Sample> samples;
  control::ControlOutput output;
  bool has_output = false;
  double last_state_stamp_s = -1.0;

  const double dt = sim.stepDuration();
  const long truth_every = std::max(1L, std::lround(1.0 / (kGroundTruthRateHz * dt)));
  const long status_every = std::max(1L, std::lround(1.0 / (setup.flight_status_rate_hz * dt)));
  const long operator_every = std::max(1L, std::lround(1.0 / (setup.operator_rate_hz * dt)));

  OperatorPhase phase = OperatorPhase::kWaitOdometry;
  double phase_start_s = 0.0;
  double window_start_s = -1.0;
  double window_end_s = -1.0;
  std::size_t segment = 0;
  std::uint32_t sequence = 0;
  const auto fail = [&](const std::string& why)
  {
    result.failure = why + " (controller: " + control::toString(controller.state()) + ")";
    phase = OperatorPhase::kDone;
  };
  const auto send = [&](double v2, double v3, double yaw_rate, bool enable,
                        control::OrientationMode mode, double now_s)
  {
    control::OperatorCommand command;
    command.sequence = ++sequence;
    command.v2_mps = v2;
    command.v3_mps = v3;
    command.yaw_rate_radps = yaw_rate;
    command.orientation_mode = static_cast<int>(mode);
    command.stick_mapping = static_cast<int>(scenario.mapping);
    command.enable = enable;
    command.stamp_s = now_s;
    std::string why;
    controller.onOperatorCommand(command, now_s, &why);
  };
  const auto enter = [&](OperatorPhase next, double now_s)
  {
    phase = next;
    phase_start_s = now_s;
  };

  for (long step = 0; phase != OperatorPhase::kDone; ++step)
  {
    sim.step();
    const double now = sim.time();
    if (step % status_every == 0)
      controller.onFlightStatus(static_cast<control::FlightStatus>(sim.autopilot().flightStatus()),
                                now);

    if (step % truth_every == 0)
    {
      const sim::QuadrotorModel& vehicle = sim.vehicle();
      sim::OdometrySample truth;
      truth.stamp_s = now;
      truth.position_m = vehicle.state().position_m;
      truth.orientation = vehicle.orientation();
      truth.linear_velocity_body_mps =
          vehicle.orientation().conjugate() * vehicle.state().velocity_mps;
      truth.angular_velocity_body_rad_s = vehicle.angularVelocityBody();
      localization.push(truth, now);
      for (const sim::OdometrySample& estimate : localization.popReady(now))
      {
        control::VehicleState state;
        state.position = estimate.position_m;
        state.velocity = estimate.orientation * estimate.linear_velocity_body_mps;
        const Eigen::Matrix3d r = estimate.orientation.toRotationMatrix();
        state.yaw_rad = std::atan2(r(1, 0), r(0, 0));
        state.thrust_axis = r.col(2);
        state.stamp_s = estimate.stamp_s;
        const double state_dt = last_state_stamp_s < 0.0 ? 0.0 : state.stamp_s - last_state_stamp_s;
        last_state_stamp_s = state.stamp_s;
        output = controller.update(state, state_dt);
        has_output = true;
        if (output.send_setpoint)
        {
          sim::GenericSetpoint setpoint;
          setpoint.x = output.attitude.roll_rad;
          setpoint.y = output.attitude.pitch_rad;
          setpoint.z = output.attitude.thrust_percent;
          setpoint.yaw = output.yaw_rate_cmd_radps;
          setpoint.flag = kFlagAngleThrustYawRateBody;
          sim.submitSetpoint(setpoint);
        }
      }
      if (has_output)
        samples.push_back(Sample{now, evaluator_surface.distance(vehicle.state().position_m),
                                 output.subplane, !output.active_edges.empty()});
    }

    if (step % operator_every != 0)
      continue;
    // The scripted operator (scripts/scripted_operator), one tick at its command rate.
    const control::MissionState state = controller.state();
    const bool held_on_surface =
        state == control::MissionState::kHold && has_output && output.on_surface;
    switch (phase)
    {
      case OperatorPhase::kWaitOdometry:
        if (!has_output)
          break;
        if (!controller.canTakeoff(&reason))
        {
          fail("take-off refused: " + reason);
          break;
        }
        sim.setControlAuthority(true);
        if (!sim.startTask(sim::Task::kTakeoff).result)
        {
          fail("the autopilot refused the take-off");
          break;
        }
        controller.takeoffStarted(now);
        enter(OperatorPhase::kTakeoff, now);
        break;
      case OperatorPhase::kTakeoff:
        if (state == control::MissionState::kHold)
        {
          if (!controller.requestEngage(&reason))
            fail("engage refused: " + reason);
          else
            enter(OperatorPhase::kApproach, now);
        }
        else if (now - phase_start_s > setup.timeout_s)
          fail("take-off did not end");
        break;
      case OperatorPhase::kApproach:
        send(0.0, 0.0, 0.0, true, scenario.orientation_mode, now);
        if (held_on_surface)
          enter(OperatorPhase::kSettle, now);
        else if (now - phase_start_s > setup.timeout_s)
          fail("the approach did not end on the surface");
        break;
      case OperatorPhase::kSettle:
        send(0.0, 0.0, 0.0, true, scenario.orientation_mode, now);
        if (now - phase_start_s >= scenario.settle_s)
        {
          enter(OperatorPhase::kSegments, now);
          window_start_s = now;
          segment = 0;
        }
        break;
      case OperatorPhase::kSegments:
      {
        while (segment < scenario.segments.size() &&
               now - phase_start_s >= scenario.segments[segment].duration_s)
        {
          phase_start_s += scenario.segments[segment].duration_s;
          ++segment;
        }
        if (segment == scenario.segments.size())
        {
          window_end_s = now;
          send(0.0, 0.0, 0.0, true, scenario.orientation_mode, now);
          enter(OperatorPhase::kBeforeLanding, now);
          break;
        }
        const ScenarioSegment& seg = scenario.segments[segment];
        send(seg.v2_mps, seg.v3_mps, seg.yaw_rate_radps, seg.enable, seg.orientation_mode, now);
        break;
      }
      case OperatorPhase::kBeforeLanding:
        send(0.0, 0.0, 0.0, true, scenario.orientation_mode, now);
        if (now - phase_start_s >= kLandingWaitS)
        {
          if (!controller.canLand(&reason) || !sim.startTask(sim::Task::kLand).result)
            fail("landing refused: " + reason);
          else
          {
            controller.landingStarted();
            enter(OperatorPhase::kLanding, now);
          }
        }
        break;
      case OperatorPhase::kLanding:
        if (state == control::MissionState::kIdle)
        {
          result.completed = true;
          phase = OperatorPhase::kDone;
        }
        else if (now - phase_start_s > setup.timeout_s)
          fail("the landing did not end");
        break;
      case OperatorPhase::kDone:
        break;
    }
  }

  if (window_start_s < 0.0 || window_end_s < 0.0)
    return result;
  // The flight report's indicators over the mission window (scripts/flight_report.py).
  std::vector<Sample> window;
  for (const Sample& s : samples)
    if (s.t_s >= window_start_s && s.t_s <= window_end_s)
      window.push_back(s);
  if (window.size() < 10)
  {
    result.completed = false;
    result.failure = "fewer than 10 samples in the mission window";
    return result;
  }
  const double sample_s = 1.0 / kGroundTruthRateHz;
  double total = 0.0, under_5 = 0.0, under_10 = 0.0, last_fence_s = -1e9;
  for (std::size_t i = 0; i < window.size(); ++i)
  {
    const Sample& s = window[i];
    total += sample_s;
    under_5 += s.distance_m < 0.05 ? sample_s : 0.0;
    under_10 += s.distance_m < 0.10 ? sample_s : 0.0;
    result.max_distance_m = std::max(result.max_distance_m, s.distance_m);
    if (s.fence)
    {
      if ((i == 0 || !window[i - 1].fence) && s.t_s - last_fence_s >= kFenceGapS)
        ++result.fence_activations;
      last_fence_s = s.t_s;
    }
    if (i > 0 && s.subplane != window[i - 1].subplane)
    {
      ++result.transitions;
      for (const Sample& w : window)
        if (w.t_s >= s.t_s - 1.0 && w.t_s <= s.t_s + 3.0)
          result.max_transition_overshoot_m =
              std::max(result.max_transition_overshoot_m, w.distance_m);
    }
  }
  result.mission_time_s = window.back().t_s - window.front().t_s;
  result.under_5cm = under_5 / total;
  result.under_10cm = under_10 / total;
  return result;
}

}  // namespace robustness
}  // namespace surface_teleop
