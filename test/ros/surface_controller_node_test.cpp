// rostest: the surface_controller node, driven by synthetic odometry from a double integrator
// that flies the setpoints it publishes. The checker also plays the autopilot's services.
#include "surface_teleop/ros/controller_conversions.h"
#include "surface_teleop/ros/teleop_command_link.h"

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/UInt8.h>
#include <std_srvs/Trigger.h>
#include <surface_teleop/AuthenticatedAction.h>
#include <surface_teleop/ControllerStatus.h>
#include <surface_teleop/DroneTaskControl.h>
#include <surface_teleop/SDKControlAuthority.h>
#include <surface_teleop/SetSurface.h>
#include <surface_teleop/TeleopCommand.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>

using surface_teleop::ControllerStatus;

namespace
{
constexpr double kHoverPercent = 40.0;  // config/controller.yaml
constexpr double kG = 9.80665;

class Harness
{
public:
  Harness()
  {
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("/state/odometry", 10);
    command_pub_ = nh_.advertise<surface_teleop::TeleopCommand>("/teleop/command", 10);
    flight_status_pub_ = nh_.advertise<std_msgs::UInt8>("/dji_sdk/flight_status", 10, true);
    setpoint_sub_ =
        nh_.subscribe("/dji_sdk/flight_control_setpoint_generic", 10, &Harness::onSetpoint, this);
    status_sub_ = nh_.subscribe("/surface_controller/status", 10, &Harness::onStatus, this);
    authority_srv_ =
        nh_.advertiseService("/dji_sdk/sdk_control_authority", &Harness::onAuthority, this);
    task_srv_ = nh_.advertiseService("/dji_sdk/drone_task_control", &Harness::onTask, this);
    // The test signs with key 4 of the key file its launch file created.
    signer_ = surface_teleop::ros_glue::MessageSigner::fromParameters(ros::NodeHandle("~"));
    actions = std::make_unique<surface_teleop::ros_glue::MissionActionClient>(ros::NodeHandle("~"));
    position_ = Eigen::Vector3d(7.0, 0.0, 0.0);
    timer_ = nh_.createTimer(ros::Duration(0.01), &Harness::onTick, this);
  }

  // Publishes odometry while `odometry_on` and integrates the last setpoint.
  void onTick(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double dt = 0.01;
    if (airborne_ && has_setpoint_ && (ros::Time::now() - setpoint_time_).toSec() < 0.1)
    {
      const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(setpoint_.axes[1], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(setpoint_.axes[0], Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const Eigen::Vector3d a =
          r * Eigen::Vector3d::UnitZ() * kG * setpoint_.axes[2] / kHoverPercent -
          Eigen::Vector3d(0.0, 0.0, kG);
      position_ += dt * velocity_ + 0.5 * dt * dt * a;
      velocity_ += dt * a;
      yaw_ += dt * setpoint_.axes[3];
    }
    else
    {
      velocity_.setZero();  // levelled by the autopilot, no wind: it stays
    }
    if (!odometry_on)
      return;
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time::now();
    odom.header.frame_id = "map";
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = position_.x();
    odom.pose.pose.position.y = position_.y();
    odom.pose.pose.position.z = position_.z();
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()));
    odom.pose.pose.orientation.w = q.w();
    odom.pose.pose.orientation.z = q.z();
    const Eigen::Vector3d v_body = q.inverse() * velocity_;  // nav_msgs: twist in child frame
    odom.twist.twist.linear.x = v_body.x();
    odom.twist.twist.linear.y = v_body.y();
    odom.twist.twist.linear.z = v_body.z();
    odom_pub_.publish(odom);
  }

  void onSetpoint(const sensor_msgs::Joy& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    setpoint_ = msg;
    has_setpoint_ = true;
    setpoint_time_ = ros::Time::now();
    ++setpoints_;
  }
  void onStatus(const ControllerStatus& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = msg;
    ++statuses_;
  }
  bool onAuthority(surface_teleop::SDKControlAuthority::Request& req,
                   surface_teleop::SDKControlAuthority::Response& res)
  {
    authority_requests_ += req.control_enable == 1;
    res.result = true;
    return true;
  }
  bool onTask(surface_teleop::DroneTaskControl::Request& req,
              surface_teleop::DroneTaskControl::Response& res)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_task_ = req.task;
    res.result = true;
    if (req.task == surface_teleop::DroneTaskControl::Request::TASK_TAKEOFF)
    {
      position_.z() = 1.2;  // the autopilot's take-off height
      airborne_ = true;
    }
    return true;
  }

  // A command as the ground station signs it (stamped `stamp_offset_s` from now).
  surface_teleop::TeleopCommand command(double v2, double v3, bool enable, double yaw_rate = 0.0,
                                        double stamp_offset_s = 0.0)
  {
    surface_teleop::TeleopCommand c;
    c.header.stamp = ros::Time::now() + ros::Duration(stamp_offset_s);
    c.sequence = ++sequence_;
    c.v_tangential_2 = v2;
    c.v_tangential_3 = v3;
    c.yaw_rate = yaw_rate;
    c.enable = enable;
    std::string reason;
    EXPECT_TRUE(signer_->sign(&c, &reason)) << reason;
    return c;
  }
  void sendCommand(double v2, double v3, bool enable, double yaw_rate = 0.0)
  {
    command_pub_.publish(command(v2, v3, enable, yaw_rate));
  }
  void publish(const surface_teleop::TeleopCommand& c)
  {
    command_pub_.publish(c);
  }
  void sendFlightStatus(std::uint8_t status)
  {
    std_msgs::UInt8 m;
    m.data = status;
    flight_status_pub_.publish(m);
  }

  // Waits (sending `each` every 20 ms) until `done` holds or `timeout_s` passes.
  bool waitFor(const std::function<bool(const ControllerStatus&)>& done, double timeout_s,
               const std::function<void()>& each = nullptr)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < end)
    {
      if (each)
        each();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (statuses_ > 0 && done(status_))
          return true;
      }
      ros::WallDuration(0.02).sleep();
    }
    return false;
  }

  ControllerStatus status()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }
  sensor_msgs::Joy setpoint()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return setpoint_;
  }
  int setpointCount()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return setpoints_;
  }

  ros::NodeHandle nh_;
  std::atomic<bool> odometry_on{true};
  std::atomic<int> authority_requests_{0};
  std::uint32_t sequence_ = 0;

private:
  std::mutex mutex_;
  ros::Publisher odom_pub_, command_pub_, flight_status_pub_;
  ros::Subscriber setpoint_sub_, status_sub_;
  ros::ServiceServer authority_srv_, task_srv_;
  ros::Timer timer_;
  Eigen::Vector3d position_, velocity_ = Eigen::Vector3d::Zero();
  double yaw_ = 0.0;
  bool airborne_ = false;
  bool has_setpoint_ = false;
  ros::Time setpoint_time_;
  sensor_msgs::Joy setpoint_;
  ControllerStatus status_;
  int setpoints_ = 0;
  int statuses_ = 0;
  int last_task_ = -1;
  std::unique_ptr<surface_teleop::ros_glue::MessageSigner> signer_;

public:
  std::unique_ptr<surface_teleop::ros_glue::MissionActionClient> actions;
};

Harness* harness = nullptr;

using Action = surface_teleop::AuthenticatedAction::Request;

bool trigger(std::uint8_t action, std::string* message)
{
  return harness->actions->call(action, message, 10.0);
}

}  // namespace

// Tests run in order: one flight, from the ground to tele-operation and back.
TEST(SurfaceControllerNode, OnTheGroundItPublishesStatusAndNoSetpoint)
{
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus&) { return true; }, 15.0))
      << "no /surface_controller/status";
  const ControllerStatus s = harness->status();
  EXPECT_EQ(s.state, ControllerStatus::STATE_IDLE);
  EXPECT_EQ(s.surface_type, ControllerStatus::SURFACE_CYLINDER);
  EXPECT_NEAR(s.distance_to_surface, std::hypot(7.0 - 4.5, 1.0), 1e-6);
  EXPECT_EQ(harness->setpointCount(), 0);
}

TEST(SurfaceControllerNode, TakeoffEngageAndTeleopKeepTheMavOnTheCylinder)
{
  std::string message;
  ASSERT_TRUE(trigger(Action::TAKEOFF, &message)) << message;
  EXPECT_GE(harness->authority_requests_.load(), 1);
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s)
                               { return s.state == ControllerStatus::STATE_TAKING_OFF; },
                               5.0));
  harness->sendFlightStatus(3);  // IN_AIR_STANDBY
  ASSERT_TRUE(harness->waitFor(
      [](const ControllerStatus& s) { return s.state == ControllerStatus::STATE_HOLD; }, 5.0));
  ASSERT_TRUE(trigger(Action::ENGAGE, &message)) << message;
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s)
                               { return s.state == ControllerStatus::STATE_HOLD && s.on_surface; },
                               40.0))
      << "approach did not end on the surface";
  const auto push = [] { harness->sendCommand(0.5, 0.2, true); };
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s)
                               { return s.state == ControllerStatus::STATE_TELEOP; },
                               5.0, push));
  double worst = 0.0;
  harness->waitFor(
      [&worst](const ControllerStatus& s)
      {
        worst = std::max(worst, s.distance_to_surface);
        return false;
      },
      6.0, push);
  EXPECT_LT(worst, 0.05) << "the MAV left the cylinder's 5 cm band";
  const sensor_msgs::Joy sp = harness->setpoint();
  ASSERT_EQ(sp.axes.size(), 5u);
  EXPECT_EQ(static_cast<int>(sp.axes[4]), 0x2A);  // ANGLE | THRUST | YAW_RATE | BODY
  EXPECT_GT(sp.axes[2], 30.0);                    // thrust near the 40 % hover
  EXPECT_LT(sp.axes[2], 50.0);
  const ControllerStatus s = harness->status();
  EXPECT_NEAR(s.v_operator_2, 0.5, 1e-9);
  EXPECT_NEAR(std::hypot(s.v_des.x, s.v_des.y), 0.5, 1e-6);
}

TEST(SurfaceControllerNode, NanCommandIsRefusedAndCounted)
{
  const std::uint32_t before = harness->status().commands_rejected;
  harness->sendCommand(std::nan(""), 0.0, true);
  ASSERT_TRUE(harness->waitFor(
      [before](const ControllerStatus& s) { return s.commands_rejected == before + 1; }, 3.0));
  EXPECT_EQ(harness->status().state, ControllerStatus::STATE_TELEOP);  // last good kept
  // Then silence: the link times out and the MAV holds on the surface.
  ASSERT_TRUE(harness->waitFor(
      [](const ControllerStatus& s)
      { return !s.teleop_link_ok && s.state == ControllerStatus::STATE_HOLD && s.on_surface; },
      3.0));
}

TEST(SurfaceControllerNode, ForgedReplayedAndFutureCommandsAreRefusedAndCounted)
{
  const auto push = [] { harness->sendCommand(0.3, 0.0, true); };
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s)
                               { return s.state == ControllerStatus::STATE_TELEOP; },
                               5.0, push));
  const ControllerStatus before = harness->status();
  EXPECT_TRUE(before.link_authenticated);
  // Unsigned, then tampered after signing, then replayed, then stamped one hour ahead.
  surface_teleop::TeleopCommand unsigned_command;
  unsigned_command.header.stamp = ros::Time::now();
  unsigned_command.sequence = 1000000;
  unsigned_command.enable = true;
  unsigned_command.v_tangential_2 = -0.5;
  harness->publish(unsigned_command);
  surface_teleop::TeleopCommand tampered = harness->command(0.3, 0.0, true);
  tampered.v_tangential_2 = -0.5;
  harness->publish(tampered);
  const surface_teleop::TeleopCommand replayed = harness->command(0.3, 0.0, true);
  harness->publish(replayed);
  harness->publish(replayed);
  harness->publish(harness->command(-0.5, 0.0, true, 0.0, 3600.0));
  ASSERT_TRUE(harness->waitFor(
      [&before](const ControllerStatus& s)
      {
        return s.commands_refused_bad_tag == before.commands_refused_bad_tag + 2 &&
               s.commands_refused_replay == before.commands_refused_replay + 1 &&
               s.commands_refused_future == before.commands_refused_future + 1;
      },
      3.0, push))
      << "refusals not counted";
  EXPECT_EQ(harness->status().commands_rejected, before.commands_rejected + 4);
  EXPECT_EQ(harness->status().state, ControllerStatus::STATE_TELEOP);
  EXPECT_GT(harness->status().v_operator_2, 0.0) << "a refused command was flown";
}

TEST(SurfaceControllerNode, OnlyAuthenticatedActionsAreServed)
{
  // The plain services are not offered with authentication on ...
  EXPECT_FALSE(ros::service::exists("/surface_controller/land", false));
  EXPECT_FALSE(ros::service::exists("/surface_controller/set_surface", false));
  // ... and an action without a valid tag is refused.
  surface_teleop::AuthenticatedAction srv;
  srv.request.action = Action::LAND;
  srv.request.stamp = ros::Time::now();
  srv.request.key_id = 4;
  srv.request.counter = std::uint64_t{1} << 40;
  srv.request.tag.assign(32, 0);
  ASSERT_TRUE(ros::service::call("/surface_controller/authenticated_action", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("bad tag"), std::string::npos) << srv.response.message;
  ros::WallDuration(0.1).sleep();
  EXPECT_NE(harness->status().state, ControllerStatus::STATE_LANDING);
  EXPECT_GE(harness->status().actions_refused, 1u);
}

TEST(SurfaceControllerNode, MalformedSurfaceIsRefusedAndTheCurrentOneKept)
{
  surface_teleop::SetSurface srv;
  srv.request.type = surface_teleop::SetSurface::Request::PLANE;
  srv.request.u1.x = 1.0;
  srv.request.u2.x = 1.0;  // not orthogonal to u1
  srv.request.width1 = 10.0;
  srv.request.width2 = 5.0;
  std::string message;
  EXPECT_FALSE(harness->actions->setSurface(srv.request, &message));
  EXPECT_NE(message.find("orthogonal"), std::string::npos) << message;
  ros::WallDuration(0.2).sleep();
  const ControllerStatus s = harness->status();
  EXPECT_EQ(s.surface_type, ControllerStatus::SURFACE_CYLINDER);
  EXPECT_LT(s.distance_to_surface, 0.05);
}

TEST(SurfaceControllerNode, ValidSurfaceIsTakenAndShownOnTheParameterServer)
{
  surface_teleop::SetSurface srv;
  srv.request.type = surface_teleop::SetSurface::Request::CYLINDER;
  srv.request.point.z = 1.0;
  srv.request.radius = 5.0;
  srv.request.height = 6.0;
  std::string message;
  EXPECT_TRUE(harness->actions->setSurface(srv.request, &message)) << message;
  double radius = 0.0;
  EXPECT_TRUE(ros::param::get("/surface_controller/surface/radius", radius));
  EXPECT_DOUBLE_EQ(radius, 5.0);
  // In flight, a new surface means hold where the MAV is until engaged onto it.
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s)
                               { return s.state == ControllerStatus::STATE_HOLD && !s.on_surface; },
                               3.0));
  ASSERT_TRUE(trigger(Action::ENGAGE, &message)) << message;
  ASSERT_TRUE(harness->waitFor(
      [](const ControllerStatus& s) {
        return s.state == ControllerStatus::STATE_HOLD && s.on_surface &&
               s.distance_to_surface < 0.05;
      },
      30.0))
      << "did not fly onto the new 5 m cylinder";
}

TEST(SurfaceControllerNode, LostOdometryStopsTheSetpointsAndIsReported)
{
  harness->odometry_on = false;
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s) { return !s.odometry_ok; }, 3.0));
  const int count = harness->setpointCount();
  ros::WallDuration(0.5).sleep();
  EXPECT_EQ(harness->setpointCount(), count);
  harness->odometry_on = true;
  ASSERT_TRUE(harness->waitFor([](const ControllerStatus& s) { return s.odometry_ok; }, 3.0));
  EXPECT_GT(harness->setpointCount(), count);
}

TEST(SurfaceControllerNode, LandingEndsIdle)
{
  std::string message;
  ASSERT_TRUE(trigger(Action::LAND, &message)) << message;
  ASSERT_TRUE(harness->waitFor(
      [](const ControllerStatus& s) { return s.state == ControllerStatus::STATE_LANDING; }, 3.0));
  harness->sendFlightStatus(1);  // ON_GROUND_STANDBY
  ASSERT_TRUE(harness->waitFor(
      [](const ControllerStatus& s) { return s.state == ControllerStatus::STATE_IDLE; }, 3.0));
}

// Parameter errors name the parameter the user wrote (issue 11 part 3), not a core field or a
// malformed graph name; misspelled keys and a value in place of a block are reported.
TEST(SurfaceControllerParameters, ErrorsNameTheParameterAndUnknownKeysAreFound)
{
  ros::NodeHandle ns("/controller_parameters_scratch");
  const auto errorFor = [&ns](const std::string& name, double value)
  {
    ros::param::del("/controller_parameters_scratch");
    ns.setParam(name, value);
    try
    {
      surface_teleop::ros_glue::readControllerConfig(surface_teleop::ros_glue::ParamReader(ns));
    }
    catch (const surface_teleop::ros_glue::ParameterError& e)
    {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  for (const auto& bad :
       std::vector<std::pair<std::string, double>>{{"anticipation/lookahead_s", 5.0},
                                                   {"anticipation/tunnel_junction_radius_m", -1.0},
                                                   {"feedback/max_tilt_deg", 90.0},
                                                   {"input/max_speed_mps", 100.0},
                                                   {"mission/hold_capture_speed_mps", 50.0},
                                                   {"prediction/command_latency_s", 2.0}})
  {
    const std::string error = errorFor(bad.first, bad.second);
    EXPECT_NE(error.find("/controller_parameters_scratch/" + bad.first), std::string::npos)
        << bad.first << ": " << error;
  }
  ros::param::del("/controller_parameters_scratch");
  ns.setParam("feedback/kp_horizonal", 2.0);
  ns.setParam("yaw", std::string("fast"));
  ns.setParam("feedback/kp_horizontal", 2.0);
  const surface_teleop::ros_glue::ParamReader params(ns);
  surface_teleop::ros_glue::readControllerConfig(params);
  std::vector<std::string> unused = params.unusedParameters();
  std::sort(unused.begin(), unused.end());
  EXPECT_EQ(unused, (std::vector<std::string>{"feedback/kp_horizonal", "yaw"}));
  ros::param::del("/controller_parameters_scratch");
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "surface_controller_node_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  Harness h;
  harness = &h;
  const int result = RUN_ALL_TESTS();
  harness = nullptr;
  return result;
}
