#include "surface_teleop/ros/teleop_ground_station.h"

#include <chrono>
#include <iomanip>
#include <sstream>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
static_assert(static_cast<int>(teleop::StickMappingId::kVerticalSurface) ==
                  TeleopCommand::MAPPING_VERTICAL_SURFACE,
              "mapping values must match TeleopCommand");
static_assert(static_cast<int>(teleop::StickMappingId::kTunnel) == TeleopCommand::MAPPING_TUNNEL,
              "mapping values must match TeleopCommand");
static_assert(static_cast<int>(teleop::OrientationMode::kAbsolute) ==
                  TeleopCommand::ORIENTATION_ABSOLUTE,
              "orientation values must match TeleopCommand");
static_assert(static_cast<int>(teleop::OrientationMode::kAutomatic) ==
                  TeleopCommand::ORIENTATION_AUTOMATIC,
              "orientation values must match TeleopCommand");

// Device timing runs on the host's monotonic clock, never on /clock: the device does not
// slow down with the simulation.
double monotonicSeconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr int kReaderWaitMs = 10;  // upper bound on how late the reader notices a lost device
constexpr double kLinkWarningPeriodS = 5.0;  // repeats the warning while the link stays down

std::unique_ptr<teleop::InputSource> makeSource(const GroundStationConfig& config)
{
  switch (config.input)
  {
    case TeleopInput::kSbus:
      return std::make_unique<teleop::SbusSource>(config.sbus);
    case TeleopInput::kKeyboard:
      return std::make_unique<teleop::KeyboardSource>(config.keyboard);
    case TeleopInput::kJoystick:
      break;
  }
  return std::make_unique<teleop::JoystickSource>(config.joystick);
}

std::string describe(const teleop::LinkHealth& health)
{
  std::string text = teleop::toString(health.state);
  if (!health.detail.empty())
  {
    text += " (" + health.detail + ")";
  }
  return text;
}
}  // namespace

TeleopCommand toMessage(const teleop::TeleopCommandData& command, std::uint32_t sequence,
                        const ros::Time& stamp)
{
  TeleopCommand message;
  message.header.stamp = stamp;
  message.sequence = sequence;
  message.v_tangential_2 = command.v_tangential_2_mps;
  message.v_tangential_3 = command.v_tangential_3_mps;
  message.yaw_rate = command.yaw_rate_radps;
  message.orientation_mode = static_cast<std::uint8_t>(command.orientation_mode);
  message.stick_mapping = static_cast<std::uint8_t>(command.stick_mapping);
  message.enable = command.enable;
  return message;
}

diagnostic_msgs::DiagnosticStatus toDiagnosticStatus(const teleop::LinkHealth& health,
                                                     const std::string& input_name,
                                                     const teleop::TeleopCommandData& command)
{
  using diagnostic_msgs::DiagnosticStatus;
  DiagnosticStatus status;
  status.name = "ground_station_joystick: operator link";
  switch (health.state)
  {
    case teleop::LinkState::kOk:
      status.level = DiagnosticStatus::OK;
      break;
    case teleop::LinkState::kNoData:
    case teleop::LinkState::kSilent:
    case teleop::LinkState::kFrameLost:
      status.level = DiagnosticStatus::WARN;
      break;
    case teleop::LinkState::kNoDevice:
    case teleop::LinkState::kFailsafe:
      status.level = DiagnosticStatus::ERROR;
      break;
  }
  status.message = describe(health);
  status.hardware_id = input_name;
  auto add = [&status](const std::string& key, const std::string& value)
  {
    diagnostic_msgs::KeyValue entry;
    entry.key = key;
    entry.value = value;
    status.values.push_back(entry);
  };
  add("input", input_name);
  add("state", teleop::toString(health.state));
  std::ostringstream age;
  age << std::fixed << std::setprecision(3) << health.input_age_s;
  add("input_age_s", age.str());
  add("enable", command.enable ? "true" : "false");
  add("stick_mapping", teleop::toString(command.stick_mapping));
  add("orientation_mode", teleop::toString(command.orientation_mode));
  for (const auto& value : health.values)
  {
    add(value.first, value.second);
    if (value.first == "device")
    {
      status.hardware_id = value.second;
    }
  }
  return status;
}

GroundStationJoystick::GroundStationJoystick(ros::NodeHandle nh, ros::NodeHandle private_nh)
  : config_(readGroundStationConfig(private_nh)),
    source_(makeSource(config_)),
    mapper_(config_.mapper),
    supervisor_(config_.supervision),
    signer_(MessageSigner::fromParameters(private_nh))
{
  command_pub_ = nh.advertise<TeleopCommand>("teleop/command", 10);
  status_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("teleop/link_status", 1, true);
  ROS_INFO(
      "ground_station_joystick: input %s, %.0f Hz, stick mapping %s, v_max %.2f m/s, "
      "omega_max %.2f rad/s, commands %s",
      toString(config_.input), config_.rate_hz,
      teleop::toString(config_.joystick.initial.stick_mapping), config_.mapper.v_max_mps,
      config_.mapper.omega_max_radps, signer_ ? "authenticated" : "NOT authenticated");
  reader_ = std::thread(&GroundStationJoystick::readDevice, this);
  timer_ = nh.createWallTimer(ros::WallDuration(1.0 / config_.rate_hz),
                              &GroundStationJoystick::publish, this);
}

GroundStationJoystick::~GroundStationJoystick()
{
  running_ = false;
  reader_.join();
}

void GroundStationJoystick::readDevice()
{
  while (running_)
  {
    source_->waitForData(kReaderWaitMs);
    std::vector<std::string> notices;
    {
      std::lock_guard<std::mutex> lock(source_mutex_);
      source_->update(monotonicSeconds());
      notices = source_->takeNotices();
    }
    for (const std::string& notice : notices)
    {
      ROS_INFO("ground_station_joystick: %s", notice.c_str());
    }
  }
}

void GroundStationJoystick::publish(const ros::WallTimerEvent&)
{
  teleop::OperatorInput input;
  teleop::LinkHealth device_health;
  {
    std::lock_guard<std::mutex> lock(source_mutex_);
    input = source_->input();
    device_health = source_->health(monotonicSeconds());
  }
  const auto result = supervisor_.supervise(mapper_.map(input), device_health);
  const teleop::TeleopCommandData& command = result.first;
  const teleop::LinkHealth& health = result.second;

  TeleopCommand message = toMessage(command, sequence_++, ros::Time::now());
  std::string reason;
  if (signer_ && !signer_->sign(&message, &reason))
    ROS_ERROR_THROTTLE(1.0, "ground_station_joystick: command not sent: %s", reason.c_str());
  else
    command_pub_.publish(message);
  logLinkChange(health);

  const ros::WallTime now = ros::WallTime::now();
  if (first_tick_ || health.state != last_state_ ||
      (now - last_status_).toSec() >= config_.status_period_s)
  {
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = ros::Time::now();
    array.status.push_back(toDiagnosticStatus(health, toString(config_.input), command));
    status_pub_.publish(array);
    last_status_ = now;
  }
  first_tick_ = false;
  last_state_ = health.state;
}

void GroundStationJoystick::logLinkChange(const teleop::LinkHealth& health)
{
  if (health.ok())
  {
    if (!first_tick_ && last_state_ != teleop::LinkState::kOk)
    {
      ROS_INFO("ground_station_joystick: operator link ok");
    }
    return;
  }
  const ros::WallTime now = ros::WallTime::now();
  if (first_tick_ || health.state != last_state_)
  {
    ROS_WARN("ground_station_joystick: operator link %s: publishing enable=false",
             describe(health).c_str());
    last_link_warning_ = now;
  }
  else if ((now - last_link_warning_).toSec() >= kLinkWarningPeriodS)
  {
    ROS_WARN("ground_station_joystick: operator link still %s: enable=false",
             describe(health).c_str());
    last_link_warning_ = now;
  }
}

}  // namespace ros_glue
}  // namespace surface_teleop
