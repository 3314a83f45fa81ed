#include "surface_teleop/ros/teleop_params.h"

#include <cmath>
#include <functional>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
using teleop::StickAxis;

void check(const ParamReader& params, const std::string& name, bool ok, const std::string& what)
{
  if (!ok)
  {
    throw ParameterError("parameter " + params.resolved(name) + " " + what);
  }
}

double readPositive(const ParamReader& params, const std::string& name, double value)
{
  params.read(name, &value);
  check(params, name, std::isfinite(value) && value > 0.0,
        "must be > 0, got " + std::to_string(value));
  return value;
}

template <typename Enum>
Enum readEnum(const ParamReader& params, const std::string& name, Enum value,
              const std::function<bool(const std::string&, Enum*)>& parse, const char* choices)
{
  std::string text;
  params.read(name, &text);
  if (!text.empty())
  {
    check(params, name, parse(text, &value),
          "must be one of " + std::string(choices) + ", got '" + text + "'");
  }
  return value;
}

teleop::AxisShaping readShaping(const ParamReader& params, const std::string& prefix,
                                teleop::AxisShaping shaping)
{
  shaping.axis = readEnum<StickAxis>(params, prefix + "/axis", shaping.axis, teleop::parseStickAxis,
                                     "left_x|left_y|right_x|right_y");
  params.read(prefix + "/dead_zone", &shaping.dead_zone);
  params.read(prefix + "/expo", &shaping.expo);
  params.read(prefix + "/inverted", &shaping.inverted);
  const std::string error = teleop::validate(shaping);
  if (!error.empty())
  {
    // The core names the field: "expo must be ...".
    throw ParameterError("parameter " + params.resolved(prefix) + "/" + error);
  }
  return shaping;
}

teleop::StickMapping readMapping(const ParamReader& params, const std::string& prefix,
                                 teleop::StickMapping mapping)
{
  mapping.v_tangential_2 = readShaping(params, prefix + "/v_tangential_2", mapping.v_tangential_2);
  mapping.v_tangential_3 = readShaping(params, prefix + "/v_tangential_3", mapping.v_tangential_3);
  mapping.yaw_rate = readShaping(params, prefix + "/yaw_rate", mapping.yaw_rate);
  return mapping;
}

int readIndex(const ParamReader& params, const std::string& name, int value, int lowest,
              int highest)
{
  params.read(name, &value);
  check(params, name, value >= lowest && value <= highest,
        "must be in [" + std::to_string(lowest) + ", " + std::to_string(highest) + "], got " +
            std::to_string(value));
  return value;
}

teleop::ChannelCalibration readCalibration(const ParamReader& params, const std::string& prefix,
                                           teleop::ChannelCalibration calibration)
{
  const int max = teleop::SbusFrame::kChannelMax;
  calibration.min = readIndex(params, prefix + "/min", calibration.min, 0, max);
  calibration.centre = readIndex(params, prefix + "/centre", calibration.centre, 0, max);
  calibration.max = readIndex(params, prefix + "/max", calibration.max, 0, max);
  const std::string error = teleop::validate(calibration);
  check(params, prefix, error.empty(), error);
  return calibration;
}

const char* const kStickNames[teleop::kStickAxisCount] = {"left_x", "left_y", "right_x", "right_y"};

void readJoystick(const ParamReader& params, GroundStationConfig* config)
{
  teleop::JoystickSource::Config& joystick = config->joystick;
  for (std::size_t i = 0; i < teleop::kStickAxisCount; ++i)
  {
    const std::string prefix = std::string("joystick/axes/") + kStickNames[i];
    joystick.axes[i].number =
        readIndex(params, prefix + "/number", joystick.axes[i].number, -1, 255);
    params.read(prefix + "/reversed", &joystick.axes[i].reversed);
  }
  joystick.enable_button =
      readIndex(params, "joystick/buttons/enable", joystick.enable_button, 0, 255);
  joystick.orientation_mode_button = readIndex(params, "joystick/buttons/orientation_mode",
                                               joystick.orientation_mode_button, -1, 255);
  joystick.stick_mapping_button =
      readIndex(params, "joystick/buttons/stick_mapping", joystick.stick_mapping_button, -1, 255);
  std::string enable_mode = joystick.enable_toggles ? "toggle" : "hold";
  params.read("joystick/enable_mode", &enable_mode);
  check(params, "joystick/enable_mode", enable_mode == "hold" || enable_mode == "toggle",
        "must be hold|toggle, got '" + enable_mode + "'");
  joystick.enable_toggles = enable_mode == "toggle";
  double silence_timeout_s = 1.0;
  params.read("joystick/silence_timeout_s", &silence_timeout_s);
  check(params, "joystick/silence_timeout_s", silence_timeout_s >= 0.0,
        "must be >= 0 (0 disables), got " + std::to_string(silence_timeout_s));
  config->supervision.silence_timeout_s = silence_timeout_s;
  config->supervision.silence_at_rest_is_loss = false;
}

void readSbus(const ParamReader& params, GroundStationConfig* config)
{
  teleop::SbusSource::Config& sbus = config->sbus;
  const int channels = static_cast<int>(teleop::SbusFrame::kChannelCount);
  for (std::size_t i = 0; i < teleop::kStickAxisCount; ++i)
  {
    const std::string name = std::string("sbus/channels/") + kStickNames[i];
    sbus.stick_channels[i] = readIndex(params, name, sbus.stick_channels[i], 0, channels);
  }
  // A receiver without a dead-man switch would fly on any valid frame: require one.
  sbus.enable_channel = readIndex(params, "sbus/channels/enable", sbus.enable_channel, 1, channels);
  sbus.orientation_mode_channel = readIndex(params, "sbus/channels/orientation_mode",
                                            sbus.orientation_mode_channel, 0, channels);
  sbus.stick_mapping_channel =
      readIndex(params, "sbus/channels/stick_mapping", sbus.stick_mapping_channel, 0, channels);
  params.read("sbus/switch_threshold", &sbus.switch_threshold);
  check(params, "sbus/switch_threshold",
        sbus.switch_threshold > -1.0 && sbus.switch_threshold < 1.0,
        "must be in (-1, 1), got " + std::to_string(sbus.switch_threshold));
  params.read("sbus/calibration_margin", &sbus.calibration_margin);
  check(params, "sbus/calibration_margin",
        sbus.calibration_margin >= 0.0 && sbus.calibration_margin <= 0.5,
        "must be in [0, 0.5] (a fraction of the half range), got " +
            std::to_string(sbus.calibration_margin));

  const teleop::ChannelCalibration fallback =
      readCalibration(params, "sbus/calibration/default", teleop::ChannelCalibration());
  for (int channel = 1; channel <= channels; ++channel)
  {
    sbus.calibration.channels[channel - 1] =
        readCalibration(params, "sbus/calibration/ch" + std::to_string(channel), fallback);
  }

  params.read("sbus/inter_frame_gap_s", &sbus.decoder.inter_frame_gap_s);
  check(params, "sbus/inter_frame_gap_s", sbus.decoder.inter_frame_gap_s < 0.007,
        "must be below the 7 ms frame period (<= 0 disables), got " +
            std::to_string(sbus.decoder.inter_frame_gap_s));
  params.read("sbus/accept_sbus2_end_bytes", &sbus.decoder.accept_sbus2_end_bytes);
  config->supervision.silence_timeout_s = readPositive(params, "sbus/timeout_s", 0.1);
  config->supervision.silence_at_rest_is_loss = true;
}
}  // namespace

const char* toString(TeleopInput input)
{
  switch (input)
  {
    case TeleopInput::kJoystick:
      return "joystick";
    case TeleopInput::kSbus:
      return "sbus";
    case TeleopInput::kKeyboard:
      return "keyboard";
  }
  return "?";
}

GroundStationConfig readGroundStationConfig(const ros::NodeHandle& private_nh)
{
  const ParamReader params(private_nh);
  GroundStationConfig config;

  std::string input = toString(config.input);
  params.read("input", &input);
  if (input == "joystick")
    config.input = TeleopInput::kJoystick;
  else if (input == "sbus")
    config.input = TeleopInput::kSbus;
  else if (input == "keyboard")
    config.input = TeleopInput::kKeyboard;
  else
    check(params, "input", false, "must be one of joystick|sbus|keyboard, got '" + input + "'");

  config.rate_hz = readPositive(params, "rate_hz", config.rate_hz);
  config.status_period_s = readPositive(params, "status_period_s", config.status_period_s);

  teleop::StickMapper::Config& mapper = config.mapper;
  params.read("v_max_mps", &mapper.v_max_mps);
  // The M100's descent speed (4 m/s) bounds any speed along a surface: a tangential direction
  // may be vertical. The controller applies the same bound to its own v_max.
  check(params, "v_max_mps", mapper.v_max_mps <= 4.0,
        "must be at most 4 m/s, the M100's descent speed, got " + std::to_string(mapper.v_max_mps));
  params.read("omega_max_radps", &mapper.omega_max_radps);
  mapper.vertical_surface =
      readMapping(params, "mappings/vertical_surface", mapper.vertical_surface);
  mapper.tunnel = readMapping(params, "mappings/tunnel", mapper.tunnel);
  const std::string mapper_error = teleop::validate(mapper);
  if (!mapper_error.empty())
  {
    // The core names the field relative to the node's namespace.
    throw ParameterError("parameter " + private_nh.getNamespace() + "/" + mapper_error);
  }

  teleop::InitialModes initial;
  initial.stick_mapping =
      readEnum<teleop::StickMappingId>(params, "stick_mapping", initial.stick_mapping,
                                       teleop::parseStickMapping, "vertical_surface|tunnel");
  initial.orientation_mode =
      readEnum<teleop::OrientationMode>(params, "orientation_mode", initial.orientation_mode,
                                        teleop::parseOrientationMode, "absolute|automatic");
  config.joystick.initial = initial;
  config.sbus.initial = initial;
  config.keyboard.initial = initial;

  teleop::ReopenBackoff::Config reopen;
  reopen.initial_delay_s = readPositive(params, "reopen_initial_delay_s", reopen.initial_delay_s);
  reopen.max_delay_s = readPositive(params, "reopen_max_delay_s", reopen.max_delay_s);
  check(params, "reopen_max_delay_s", reopen.max_delay_s >= reopen.initial_delay_s,
        "must be >= reopen_initial_delay_s");
  config.joystick.device.reopen = reopen;
  config.sbus.device.reopen = reopen;

  std::string device;
  params.read("device", &device);
  switch (config.input)
  {
    case TeleopInput::kJoystick:
      if (!device.empty())
        config.joystick.device.path = device;
      readJoystick(params, &config);
      break;
    case TeleopInput::kSbus:
      if (!device.empty())
        config.sbus.device.path = device;
      readSbus(params, &config);
      break;
    case TeleopInput::kKeyboard:
      params.read("keyboard/step", &config.keyboard.step);
      check(params, "keyboard/step", config.keyboard.step > 0.0 && config.keyboard.step <= 1.0,
            "must be in (0, 1], got " + std::to_string(config.keyboard.step));
      config.supervision.silence_timeout_s = 0.0;
      break;
  }
  return config;
}

}  // namespace ros_glue
}  // namespace surface_teleop
