// Shared by the ground_station_joystick rostest checkers: records /teleop/command and
// /teleop/link_status and waits for conditions on them. The waits have generous limits: they
// bound a failing test, they do not measure the node.
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <surface_teleop/TeleopCommand.h>

#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace surface_teleop
{
class CommandRecorder
{
public:
  explicit CommandRecorder(ros::NodeHandle& nh)
  {
    command_sub_ = nh.subscribe("/teleop/command", 10000, &CommandRecorder::onCommand, this);
    status_sub_ = nh.subscribe("/teleop/link_status", 100, &CommandRecorder::onStatus, this);
  }

  std::size_t count() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.size();
  }
  std::vector<TeleopCommand> since(std::size_t index) const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::vector<TeleopCommand>(commands_.begin() + std::min(index, commands_.size()),
                                      commands_.end());
  }
  std::string linkState() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return link_state_;
  }

  // Index of the first command at or after `from` that satisfies `condition`, or -1 when
  // none arrives within `limit_s`.
  long waitFor(std::size_t from, const std::function<bool(const TeleopCommand&)>& condition,
               double limit_s = 10.0) const
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(limit_s);
    std::size_t checked = from;
    while (ros::ok() && ros::WallTime::now() < end)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (; checked < commands_.size(); ++checked)
        {
          if (condition(commands_[checked]))
          {
            return static_cast<long>(checked);
          }
        }
      }
      ros::WallDuration(0.005).sleep();
    }
    return -1;
  }

  bool waitForLinkState(const std::string& state, double limit_s = 10.0) const
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(limit_s);
    while (ros::ok() && ros::WallTime::now() < end)
    {
      if (linkState() == state)
      {
        return true;
      }
      ros::WallDuration(0.005).sleep();
    }
    return false;
  }

  // Waits until `count` more commands have arrived after `from`.
  void waitForCount(std::size_t from, std::size_t count) const
  {
    waitFor(from + count - 1, [](const TeleopCommand&) { return true; });
  }

private:
  void onCommand(const TeleopCommand& command)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back(command);
  }
  void onStatus(const diagnostic_msgs::DiagnosticArray& array)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : array.status)
    {
      for (const auto& value : status.values)
      {
        if (value.key == "state")
        {
          link_state_ = value.value;
        }
      }
    }
  }

  mutable std::mutex mutex_;
  std::vector<TeleopCommand> commands_;
  std::string link_state_;
  ros::Subscriber command_sub_;
  ros::Subscriber status_sub_;
};

inline bool isSafe(const TeleopCommand& command)
{
  return !command.enable && command.v_tangential_2 == 0.0 && command.v_tangential_3 == 0.0 &&
         command.yaw_rate == 0.0;
}

inline bool near(double a, double b)
{
  return std::abs(a - b) < 1e-9;
}

// Every command from index `from` on (at least `at_least` of them) is a safe one.
inline void expectAllSafeFrom(const CommandRecorder& recorder, long from, std::size_t at_least,
                              const char* phase)
{
  ASSERT_GE(from, 0) << phase << ": no safe command";
  recorder.waitForCount(from, at_least);
  for (const TeleopCommand& command : recorder.since(from))
  {
    ASSERT_TRUE(isSafe(command)) << phase << ": stale command at sequence " << command.sequence;
  }
}

// The sequence goes up by exactly one per command: nothing dropped, nothing repeated. Each
// command is signed (doc/command_link.md) with the ground station's key 1 and a counter that
// also goes up by one.
inline void expectSequenceIncreasesByOne(const std::vector<TeleopCommand>& commands)
{
  for (std::size_t i = 0; i < commands.size(); ++i)
  {
    ASSERT_EQ(commands[i].key_id, 1u) << "at command " << i;
    ASSERT_EQ(commands[i].tag.size(), 32u) << "at command " << i;
    if (i == 0)
      continue;
    ASSERT_EQ(commands[i].sequence, commands[i - 1].sequence + 1) << "at command " << i;
    ASSERT_EQ(commands[i].counter, commands[i - 1].counter + 1) << "at command " << i;
  }
}

}  // namespace surface_teleop
