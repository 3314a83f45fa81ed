// Checks the running m100_sim against the DJI semantics the on-board stack relies on
// (issue 3, section 3): take-off works without authority, setpoints without authority are
// ignored, the flag decides the mode, an unsupported mode is refused with a log line, a
// stopped stream levels the vehicle and nobody holds its position; setpoints from a node that
// does not hold the authority are refused, /dji_sdk/velocity and /dji_sdk/local_position come
// at 50 Hz, clamped setpoints are logged and counted. The tests run in order on
// one simulated flight. Time is sim time (/clock from m100_sim).
#include "surface_teleop/DroneTaskControl.h"
#include "surface_teleop/SDKControlAuthority.h"
#include "surface_teleop/ros/sim_params.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/UInt8.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace
{
class SimProbe
{
public:
  SimProbe()
  {
    setpoint_pub_ = nh_.advertise<sensor_msgs::Joy>("/dji_sdk/flight_control_setpoint_generic", 10);
    attitude_sub_ = nh_.subscribe("/dji_sdk/attitude", 10, &SimProbe::onAttitude, this);
    odom_sub_ = nh_.subscribe("/sim/ground_truth/odometry", 10, &SimProbe::onOdometry, this);
    status_sub_ = nh_.subscribe("/dji_sdk/flight_status", 10, &SimProbe::onStatus, this);
    rosout_sub_ = nh_.subscribe("/rosout", 100, &SimProbe::onLog, this);
    velocity_sub_ = nh_.subscribe("/dji_sdk/velocity", 100, &SimProbe::onVelocity, this);
    local_position_sub_ =
        nh_.subscribe("/dji_sdk/local_position", 100, &SimProbe::onLocalPosition, this);
    sim_status_sub_ = nh_.subscribe("/m100_sim/status", 10, &SimProbe::onSimStatus, this);
    authority_ =
        nh_.serviceClient<surface_teleop::SDKControlAuthority>("/dji_sdk/sdk_control_authority");
    task_ = nh_.serviceClient<surface_teleop::DroneTaskControl>("/dji_sdk/drone_task_control");
  }

  // Spins until predicate() holds or timeout_s of sim time pass; true when it held.
  bool waitFor(const std::function<bool()>& predicate, double timeout_s)
  {
    const ros::Time start = ros::Time::now();
    while (ros::ok())
    {
      ros::spinOnce();
      if (predicate())
        return true;
      if (!ros::Time::now().isZero() && !start.isZero() &&
          (ros::Time::now() - start).toSec() > timeout_s)
        return false;
      ros::WallDuration(0.001).sleep();
    }
    return false;
  }

  void wait(double duration_s)
  {
    waitFor([] { return false; }, duration_s);
  }

  // Publishes the setpoint at 50 Hz of sim time for duration_s.
  void stream(double x, double y, double z, double yaw, int flag, double duration_s)
  {
    sensor_msgs::Joy joy;
    joy.axes = {float(x), float(y), float(z), float(yaw), float(flag)};
    const ros::Time end = ros::Time::now() + ros::Duration(duration_s);
    while (ros::ok() && ros::Time::now() < end)
    {
      setpoint_pub_.publish(joy);
      wait(0.02);
    }
  }

  bool callAuthority(bool obtain)
  {
    surface_teleop::SDKControlAuthority srv;
    srv.request.control_enable = obtain ? 1 : 0;
    return authority_.call(srv) && srv.response.result;
  }

  bool callTask(int task)
  {
    surface_teleop::DroneTaskControl srv;
    srv.request.task = task;
    return task_.call(srv) && srv.response.result;
  }

  bool hasLogContaining(const std::string& a, const std::string& b) const
  {
    for (const std::string& line : sim_logs_)
      if (line.find(a) != std::string::npos && line.find(b) != std::string::npos)
        return true;
    return false;
  }

  double roll() const
  {
    return roll_;
  }
  double pitch() const
  {
    return pitch_;
  }
  double height() const
  {
    return odom_.pose.pose.position.z;
  }
  // Body-frame twist; the vehicle is close to level where these are read.
  double climbRate() const
  {
    return odom_.twist.twist.linear.z;
  }
  double horizontalSpeed() const
  {
    return std::hypot(odom_.twist.twist.linear.x, odom_.twist.twist.linear.y);
  }
  bool haveData() const
  {
    return have_odom_ && have_attitude_ && !statuses_.empty();
  }
  int status() const
  {
    return statuses_.empty() ? -1 : statuses_.back();
  }
  const std::vector<int>& statusHistory() const
  {
    return statuses_;
  }

  // A value of m100_sim's ~status (-1 when not received).
  long simStatusValue(const std::string& key) const
  {
    if (sim_status_.status.empty())
      return -1;
    for (const auto& entry : sim_status_.status.front().values)
      if (entry.key == key)
        return std::stol(entry.value);
    return -1;
  }
  std::string authorityHolder() const
  {
    return sim_status_.status.empty() ? "" : sim_status_.status.front().values.front().value;
  }
  int velocityCount() const
  {
    return velocities_;
  }
  int localPositionCount() const
  {
    return local_positions_;
  }
  const geometry_msgs::Vector3Stamped& velocity() const
  {
    return velocity_;
  }
  const geometry_msgs::PointStamped& localPosition() const
  {
    return local_position_;
  }
  const nav_msgs::Odometry& groundTruth() const
  {
    return odom_;
  }

  ros::NodeHandle nh_;

private:
  void onVelocity(const geometry_msgs::Vector3Stamped::ConstPtr& msg)
  {
    velocity_ = *msg;
    ++velocities_;
  }
  void onLocalPosition(const geometry_msgs::PointStamped::ConstPtr& msg)
  {
    local_position_ = *msg;
    ++local_positions_;
  }
  void onSimStatus(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    sim_status_ = *msg;
  }
  void onAttitude(const geometry_msgs::QuaternionStamped::ConstPtr& msg)
  {
    tf2::Quaternion q(msg->quaternion.x, msg->quaternion.y, msg->quaternion.z, msg->quaternion.w);
    double yaw;
    tf2::Matrix3x3(q).getRPY(roll_, pitch_, yaw);
    have_attitude_ = true;
  }
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg)
  {
    odom_ = *msg;
    have_odom_ = true;
  }
  void onStatus(const std_msgs::UInt8::ConstPtr& msg)
  {
    if (statuses_.empty() || statuses_.back() != msg->data)
      statuses_.push_back(msg->data);
  }
  void onLog(const rosgraph_msgs::Log::ConstPtr& msg)
  {
    if (msg->name == "/m100_sim")
      sim_logs_.push_back(msg->msg);
  }

  ros::Publisher setpoint_pub_;
  ros::Subscriber attitude_sub_, odom_sub_, status_sub_, rosout_sub_, velocity_sub_,
      local_position_sub_, sim_status_sub_;
  geometry_msgs::Vector3Stamped velocity_;
  geometry_msgs::PointStamped local_position_;
  diagnostic_msgs::DiagnosticArray sim_status_;
  int velocities_ = 0, local_positions_ = 0;
  ros::ServiceClient authority_, task_;
  nav_msgs::Odometry odom_;
  double roll_ = 0.0, pitch_ = 0.0;
  bool have_odom_ = false, have_attitude_ = false;
  std::vector<int> statuses_;
  std::vector<std::string> sim_logs_;
};

SimProbe* probe = nullptr;

constexpr int kControllerFlag = 0x28;  // ANGLE + THRUST + YAW_RATE, ground frame
// Hover command of the config/m100_sim.yaml vehicle: sqrt(3.4 kg * 9.81 / 80 N) through its
// quadratic thrust curve.
constexpr double kHoverThrustPercent = 64.6;
constexpr int kAngleVerticalVelocityYawRate = 0x08;
constexpr int kHorizontalPosition = 0x80;  // needs GPS: refused indoors
}  // namespace

TEST(M100SimDjiSemantics, TakeoffWorksWithoutAuthority)
{
  ASSERT_TRUE(probe->waitFor([] { return probe->haveData(); }, 20.0)) << "no data from m100_sim";
  EXPECT_EQ(probe->status(), 1);
  // base_link stands on the skids when landed (vehicle/landed_base_height_m): the take-off
  // climbs takeoff_height_m above that.
  const double landed_height = probe->height();
  EXPECT_NEAR(landed_height, 0.148, 0.01);
  ASSERT_TRUE(probe->callTask(surface_teleop::DroneTaskControl::Request::TASK_TAKEOFF));
  ASSERT_TRUE(probe->waitFor([] { return probe->status() == 3; }, 10.0));
  EXPECT_EQ(probe->statusHistory(), (std::vector<int>{1, 2, 3}));
  EXPECT_NEAR(probe->height() - landed_height, 1.2, 0.1);
}

TEST(M100SimDjiSemantics, SetpointsWithoutAuthorityAreIgnored)
{
  const double height = probe->height();
  probe->stream(0.3, 0.0, 70.0, 0.0, kControllerFlag, 1.0);
  EXPECT_NEAR(probe->roll(), 0.0, 0.03);
  EXPECT_NEAR(probe->height(), height, 0.1);
  EXPECT_TRUE(probe->hasLogContaining("ignored", "authority"));
}

TEST(M100SimDjiSemantics, TheFlagDecidesTheMode)
{
  ASSERT_TRUE(probe->callAuthority(true));
  // ANGLE in ground frame at yaw 0: x is the roll.
  probe->stream(0.2, 0.0, kHoverThrustPercent, 0.0, kControllerFlag, 1.0);
  EXPECT_NEAR(probe->roll(), 0.2, 0.03);
  // Same z = 0.5: a 0.5 m/s climb with VERTICAL_VELOCITY ...
  probe->stream(0.0, 0.0, 0.5, 0.0, kAngleVerticalVelocityYawRate, 2.0);
  EXPECT_NEAR(probe->climbRate(), 0.5, 0.15);
  // ... 0.5 % thrust, a fall, with VERTICAL_THRUST.
  probe->stream(0.0, 0.0, 0.5, 0.0, kControllerFlag, 0.3);
  EXPECT_LT(probe->climbRate(), -1.0);
  probe->stream(0.0, 0.0, 0.0, 0.0, kAngleVerticalVelocityYawRate, 2.0);
  EXPECT_NEAR(probe->climbRate(), 0.0, 0.15);
  EXPECT_GT(probe->height(), 1.0);
}

TEST(M100SimDjiSemantics, UnsupportedModeIsRefused)
{
  probe->stream(2.0, 0.0, 0.0, 0.0, kHorizontalPosition, 1.0);
  EXPECT_TRUE(probe->hasLogContaining("refused", "HORIZONTAL_POSITION"));
  EXPECT_NEAR(probe->roll(), 0.0, 0.03);
  EXPECT_NEAR(probe->pitch(), 0.0, 0.03);
}

TEST(M100SimDjiSemantics, StoppedStreamLevelsTheVehicleNobodyHoldsItsPosition)
{
  probe->stream(0.0, 0.2, kHoverThrustPercent, 0.0, kControllerFlag, 1.0);
  EXPECT_NEAR(probe->pitch(), 0.2, 0.03);
  probe->wait(1.0);
  EXPECT_NEAR(probe->roll(), 0.0, 0.02);
  EXPECT_NEAR(probe->pitch(), 0.0, 0.02);
  EXPECT_NEAR(probe->climbRate(), 0.0, 0.2);
  EXPECT_GT(probe->horizontalSpeed(), 0.5);
  EXPECT_EQ(probe->status(), 3);
}

TEST(M100SimDjiSemantics, SetpointsFromANodeWithoutTheAuthorityAreRefusedAndCounted)
{
  // The intruder of the launch file has streamed a 0.3 rad roll throughout; the attitudes of
  // the tests above show that none was flown once this node held the authority.
  ASSERT_TRUE(
      probe->waitFor([] { return probe->simStatusValue("setpoints_from_others") > 25; }, 3.0));
  EXPECT_EQ(probe->authorityHolder(), "/m100_sim_dji_semantics");
  EXPECT_TRUE(probe->hasLogContaining("/intruder refused", "held by /m100_sim_dji_semantics"));
  EXPECT_NEAR(probe->roll(), 0.0, 0.03);
}

TEST(M100SimDjiSemantics, VelocityAndLocalPositionAtFiftyHertzFollowTheVehicle)
{
  const int velocities = probe->velocityCount(), positions = probe->localPositionCount();
  probe->stream(0.0, 0.0, 0.5, 0.0, kAngleVerticalVelocityYawRate, 2.0);
  EXPECT_NEAR(probe->velocityCount() - velocities, 100, 10);
  EXPECT_NEAR(probe->localPositionCount() - positions, 100, 10);
  // ENU, from the take-off point (the simulator starts at the map origin with base_link on
  // its skids): the climb shows on z, at the commanded rate.
  EXPECT_EQ(probe->velocity().header.frame_id, "ground_ENU");
  EXPECT_NEAR(probe->velocity().vector.z, 0.5, 0.15);
  EXPECT_NEAR(probe->localPosition().point.z, probe->height() - 0.148, 0.05);
  EXPECT_NEAR(std::hypot(probe->velocity().vector.x, probe->velocity().vector.y),
              probe->horizontalSpeed(), 0.1);
}

TEST(M100SimDjiSemantics, SetpointsBeyondTheLimitsAreClampedLoggedAndCounted)
{
  const long before = probe->simStatusValue("setpoints_clamped");
  probe->stream(3.0, 0.0, kHoverThrustPercent, 0.0, kControllerFlag, 0.1);
  probe->stream(0.0, 0.0, 0.0, 0.0, kAngleVerticalVelocityYawRate, 1.5);
  EXPECT_TRUE(probe->hasLogContaining("beyond the M100's limits", "roll 3 rad clamped"));
  EXPECT_GE(probe->simStatusValue("setpoints_clamped"), before + 3);
}

TEST(M100SimParameters, AnInvalidInitialPoseIsNamedAsTheParameterAndTyposAreFound)
{
  ros::NodeHandle ns("/m100_sim_parameters_scratch");
  ns.setParam("initial_pose/x", std::nan(""));
  ns.setParam("initial_pose/yaw_deg", 90.0);  // misspelled: the key is initial_pose/yaw
  const surface_teleop::ros_glue::ParamReader params(ns);
  try
  {
    surface_teleop::ros_glue::throwIfInvalid(
        params, surface_teleop::sim::validate(surface_teleop::ros_glue::readM100SimConfig(params)));
    ADD_FAILURE() << "a NaN initial pose was accepted";
  }
  catch (const surface_teleop::ros_glue::ParameterError& e)
  {
    EXPECT_NE(std::string(e.what()).find("/m100_sim_parameters_scratch/initial_pose/x"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(params.unusedParameters(), std::vector<std::string>{"initial_pose/yaw_deg"});
  ros::param::del("/m100_sim_parameters_scratch");
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "m100_sim_dji_semantics");
  SimProbe sim_probe;
  probe = &sim_probe;
  return RUN_ALL_TESTS();
}
