// The ground_station_joystick node: one operator input device -> /teleop/command at a fixed
// rate, plus /teleop/link_status. A reader thread sleeps on the device and takes each read
// as it arrives (the SBUS decoder needs the arrival times to see the inter-frame gaps); a
// wall-clock timer publishes, so the rate holds when the simulation runs on /clock.
#pragma once

#include "surface_teleop/ros/teleop_command_link.h"
#include "surface_teleop/ros/teleop_params.h"
#include "surface_teleop/teleop/input_sources.h"
#include "surface_teleop/teleop/link_health.h"
#include "surface_teleop/teleop/stick_mapper.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <surface_teleop/TeleopCommand.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

namespace surface_teleop
{
namespace ros_glue
{
// Core command -> message; the sequence and stamp are the publisher's.
TeleopCommand toMessage(const teleop::TeleopCommandData& command, std::uint32_t sequence,
                        const ros::Time& stamp);

// Link health -> one diagnostic status: OK when the link is ok, WARN while waiting for data
// or on a lost frame or silence, ERROR without device or in failsafe.
diagnostic_msgs::DiagnosticStatus toDiagnosticStatus(const teleop::LinkHealth& health,
                                                     const std::string& input_name,
                                                     const teleop::TeleopCommandData& command);

class GroundStationJoystick
{
public:
  // Throws ParameterError (naming the parameter) when the configuration is invalid.
  GroundStationJoystick(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~GroundStationJoystick();

private:
  void readDevice();
  void publish(const ros::WallTimerEvent& event);
  void logLinkChange(const teleop::LinkHealth& health);

  GroundStationConfig config_;
  std::unique_ptr<teleop::InputSource> source_;
  std::mutex source_mutex_;  // guards source_ between the reader thread and the timer
  std::atomic<bool> running_{true};
  std::thread reader_;

  teleop::StickMapper mapper_;
  teleop::LinkSupervisor supervisor_;
  std::unique_ptr<MessageSigner> signer_;  // null: auth/enabled false
  std::uint32_t sequence_ = 0;
  teleop::LinkState last_state_ = teleop::LinkState::kNoDevice;
  bool first_tick_ = true;
  ros::WallTime last_status_;
  ros::WallTime last_link_warning_;

  ros::Publisher command_pub_;
  ros::Publisher status_pub_;
  ros::WallTimer timer_;
};

}  // namespace ros_glue
}  // namespace surface_teleop
