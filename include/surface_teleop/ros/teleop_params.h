// Parameters of the ground_station_joystick node -> the teleop core's Config structs, checked
// once at start-up. Every parameter is documented in doc/ground_station_joystick.md.
#pragma once

#include "surface_teleop/ros/param_reader.h"
#include "surface_teleop/teleop/input_sources.h"
#include "surface_teleop/teleop/link_health.h"
#include "surface_teleop/teleop/stick_mapper.h"

#include <string>

namespace surface_teleop
{
namespace ros_glue
{
enum class TeleopInput
{
  kJoystick,
  kSbus,
  kKeyboard
};

struct GroundStationConfig
{
  TeleopInput input = TeleopInput::kJoystick;
  double rate_hz = 50.0;  // DJI advises 50 Hz command streams (ARCHITECTURE section 5)
  double status_period_s = 0.5;
  teleop::StickMapper::Config mapper;
  teleop::JoystickSource::Config joystick;
  teleop::SbusSource::Config sbus;
  teleop::KeyboardSource::Config keyboard;
  // For the selected input: SBUS streams continuously, a joystick reports changes only.
  teleop::LinkSupervisor::Config supervision;
};

// Reads the private parameters of the node. Throws ParameterError naming the first parameter
// that has the wrong type or an invalid value.
GroundStationConfig readGroundStationConfig(const ros::NodeHandle& private_nh);

const char* toString(TeleopInput input);

}  // namespace ros_glue
}  // namespace surface_teleop
