#include "surface_teleop/ros/sim_m100_node.h"

#include "surface_teleop/ros/sim_params.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/BatteryState.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/Float32.h>
#include <std_msgs/UInt8.h>

#include <algorithm>
#include <sstream>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
// ros::Time(0) means "no clock yet" to roscpp and "latest" to tf: sim time starts after it.
constexpr double kClockEpochS = 1.0;
// When the machine cannot keep real_time_factor, give up the backlog past this much sim time
// rather than stepping in a burst.
constexpr double kMaxBacklogS = 0.1;
// dji_sdk responses: CMD set 0x01 (control), CMD ids of the OPEN protocol.
constexpr std::uint8_t kCmdSetControl = 0x01;
constexpr std::uint8_t kCmdIdAuthority = 0x00;
constexpr std::uint8_t kCmdIdTask = 0x01;
constexpr std::uint8_t kCmdIdArm = 0x02;

geometry_msgs::Quaternion toMsg(const Eigen::Quaterniond& q)
{
  geometry_msgs::Quaternion msg;
  msg.w = q.w();
  msg.x = q.x();
  msg.y = q.y();
  msg.z = q.z();
  return msg;
}

geometry_msgs::Vector3 toMsg(const Eigen::Vector3d& v)
{
  geometry_msgs::Vector3 msg;
  msg.x = v.x();
  msg.y = v.y();
  msg.z = v.z();
  return msg;
}

template <typename Response>
void fillAck(const sim::Ack& ack, std::uint8_t cmd_id, Response* res)
{
  res->result = ack.result;
  res->cmd_set = kCmdSetControl;
  res->cmd_id = cmd_id;
  res->ack_data = static_cast<std::uint32_t>(ack.result ? sim::AckCode::kOk : ack.code);
}

void checkRate(const ParamReader& params, const std::string& name, double rate_hz,
               double physics_rate_hz)
{
  if (!(rate_hz > 0.0 && rate_hz <= physics_rate_hz))
  {
    std::ostringstream out;
    out << "invalid parameter " << params.resolved(name)
        << " must be in (0, physics_rate_hz = " << physics_rate_hz << "] (got " << rate_hz << ")";
    throw ParameterError(out.str());
  }
}
}  // namespace

bool M100SimNode::Schedule::due(double now_s)
{
  constexpr double kToleranceS = 1e-9;
  if (now_s + kToleranceS < next_s)
    return false;
  next_s += period_s;
  if (next_s <= now_s)
    next_s = now_s + period_s;  // never publish a burst to catch up
  return true;
}

M100SimNode::M100SimNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh) : nh_(nh)
{
  const ParamReader params(private_nh);
  const sim::M100Sim::Config config = readM100SimConfig(params);
  throwIfInvalid(params, sim::validate(config));

  params.read("real_time_factor", &rates_.real_time_factor);
  if (!(rates_.real_time_factor > 0.0 && rates_.real_time_factor <= 100.0))
    throw ParameterError("invalid parameter " + params.resolved("real_time_factor") +
                         " must be in (0, 100]");
  const std::pair<const char*, double*> rates[] = {
      {"clock_rate_hz", &rates_.clock_rate_hz},
      {"imu_rate_hz", &rates_.imu_rate_hz},
      {"height_rate_hz", &rates_.height_rate_hz},
      {"flight_status_rate_hz", &rates_.flight_status_rate_hz},
      {"battery_rate_hz", &rates_.battery_rate_hz},
      {"rc_rate_hz", &rates_.rc_rate_hz},
      {"laser_rate_hz", &rates_.laser_rate_hz},
      {"ground_truth_rate_hz", &rates_.ground_truth_rate_hz},
      {"velocity_rate_hz", &rates_.velocity_rate_hz},
      {"local_position_rate_hz", &rates_.local_position_rate_hz},
      {"status_rate_hz", &rates_.sim_status_rate_hz}};
  for (const auto& rate : rates)
  {
    params.read(rate.first, rate.second);
    checkRate(params, rate.first, *rate.second, config.physics_rate_hz);
  }
  clock_.period_s = 1.0 / rates_.clock_rate_hz;
  imu_.period_s = 1.0 / rates_.imu_rate_hz;
  height_.period_s = 1.0 / rates_.height_rate_hz;
  status_.period_s = 1.0 / rates_.flight_status_rate_hz;
  battery_.period_s = 1.0 / rates_.battery_rate_hz;
  rc_.period_s = 1.0 / rates_.rc_rate_hz;
  laser_.period_s = 1.0 / rates_.laser_rate_hz;
  ground_truth_.period_s = 1.0 / rates_.ground_truth_rate_hz;
  velocity_.period_s = 1.0 / rates_.velocity_rate_hz;
  local_position_.period_s = 1.0 / rates_.local_position_rate_hz;
  sim_status_.period_s = 1.0 / rates_.sim_status_rate_hz;

  const SimStereoCamera::Config camera_config =
      SimStereoCamera::readConfig(params, config.physics_rate_hz);
  camera_.period_s = 1.0 / camera_config.rate_hz;

  sim_ = std::make_unique<sim::M100Sim>(config);
  local_origin_m_ = sim_->vehicle().state().position_m;

  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("/dji_sdk/imu", 10);
  attitude_pub_ = nh_.advertise<geometry_msgs::QuaternionStamped>("/dji_sdk/attitude", 10);
  height_pub_ = nh_.advertise<std_msgs::Float32>("/dji_sdk/height_above_takeoff", 10);
  status_pub_ = nh_.advertise<std_msgs::UInt8>("/dji_sdk/flight_status", 10);
  battery_pub_ = nh_.advertise<sensor_msgs::BatteryState>("/dji_sdk/battery_state", 10);
  rc_pub_ = nh_.advertise<sensor_msgs::Joy>("/dji_sdk/rc", 10);
  laser_pub_ = nh_.advertise<sensor_msgs::Range>("/laser_height", 10);
  ground_truth_pub_ = nh_.advertise<nav_msgs::Odometry>("/sim/ground_truth/odometry", 10);
  velocity_pub_ = nh_.advertise<geometry_msgs::Vector3Stamped>("/dji_sdk/velocity", 10);
  local_position_pub_ = nh_.advertise<geometry_msgs::PointStamped>("/dji_sdk/local_position", 10);
  sim_status_pub_ =
      ros::NodeHandle(private_nh).advertise<diagnostic_msgs::DiagnosticArray>("status", 1, true);
  setpoint_sub_ = nh_.subscribe("/dji_sdk/flight_control_setpoint_generic", 10,
                                &M100SimNode::onSetpoint, this, ros::TransportHints().tcpNoDelay());
  authority_srv_ =
      nh_.advertiseService("/dji_sdk/sdk_control_authority", &M100SimNode::onAuthority, this);
  task_srv_ = nh_.advertiseService("/dji_sdk/drone_task_control", &M100SimNode::onTask, this);
  arm_srv_ = nh_.advertiseService("/dji_sdk/drone_arm_control", &M100SimNode::onArm, this);
  if (camera_config.enabled)
    stereo_camera_ = std::make_unique<SimStereoCamera>(nh_, camera_config, params);
  // onboard.launch loads a scenario file for initial_pose: its scenario block is the scripted
  // operator's.
  params.ignore("scenario");
  params.warnUnusedParameters();

  wall_start_ = ros::WallTime::now();
  sim_start_s_ = sim_->time();
  timer_ = nh_.createWallTimer(ros::WallDuration(sim_->stepDuration() / rates_.real_time_factor),
                               &M100SimNode::onWallTimer, this);
  ROS_INFO_STREAM("m100_sim: " << config.physics_rate_hz << " Hz physics at real_time_factor "
                               << rates_.real_time_factor << ", hover thrust "
                               << sim_->vehicle().hoverThrustPercent() << " %");
}

ros::Time M100SimNode::stamp() const
{
  return ros::Time(kClockEpochS + sim_->time());
}

void M100SimNode::onWallTimer(const ros::WallTimerEvent&)
{
  double target_s =
      sim_start_s_ + (ros::WallTime::now() - wall_start_).toSec() * rates_.real_time_factor;
  if (target_s - sim_->time() > kMaxBacklogS)
  {
    ROS_WARN_THROTTLE(10.0, "m100_sim: this machine cannot keep real_time_factor %.2f",
                      rates_.real_time_factor);
    wall_start_ = ros::WallTime::now();
    sim_start_s_ = sim_->time() + kMaxBacklogS;
    target_s = sim_start_s_;
  }
  while (sim_->time() + 0.5 * sim_->stepDuration() < target_s)
  {
    sim_->step();
    publishDue();
  }
}

void M100SimNode::publishDue()
{
  const double t = sim_->time();
  const ros::Time now = stamp();
  const sim::QuadrotorModel& vehicle = sim_->vehicle();

  if (clock_.due(t))
  {
    rosgraph_msgs::Clock clock;
    clock.clock = now;
    clock_pub_.publish(clock);
  }
  if (imu_.due(t))
  {
    const sim::ImuModel::Sample sample = sim_->readImu(imu_.period_s);
    // The autopilot's AHRS estimate, not the truth: roll and pitch levelled on the accelerometer.
    const Eigen::Quaterniond reported = sim_->readAttitude(imu_.period_s);
    sensor_msgs::Imu imu;
    imu.header.stamp = now;
    imu.header.frame_id = "imu_link";
    imu.orientation = toMsg(reported);
    imu.angular_velocity = toMsg(sample.angular_velocity_rad_s);
    imu.linear_acceleration = toMsg(sample.linear_acceleration_mps2);
    imu_pub_.publish(imu);

    geometry_msgs::QuaternionStamped attitude;
    attitude.header.stamp = now;
    attitude.header.frame_id = "base_link";  // dji_sdk: "body_FLU"
    attitude.quaternion = toMsg(reported);
    attitude_pub_.publish(attitude);
  }
  if (height_.due(t))
  {
    std_msgs::Float32 height;
    height.data = static_cast<float>(sim_->readBarometricHeight(height_.period_s));
    height_pub_.publish(height);
  }
  if (status_.due(t))
  {
    std_msgs::UInt8 status;
    status.data = static_cast<std::uint8_t>(sim_->autopilot().flightStatus());
    status_pub_.publish(status);
  }
  if (battery_.due(t))
  {
    const sim::BatteryModel& b = sim_->battery();
    sensor_msgs::BatteryState battery;
    battery.header.stamp = now;
    battery.voltage = b.voltage();
    battery.current = -b.current_a();  // negative while discharging (sensor_msgs convention)
    battery.charge = b.charge_ah();
    battery.capacity = b.config().capacity_ah;
    battery.design_capacity = b.config().capacity_ah;
    battery.percentage = b.percentage();
    battery.power_supply_status = sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_DISCHARGING;
    battery.power_supply_health = sensor_msgs::BatteryState::POWER_SUPPLY_HEALTH_GOOD;
    battery.power_supply_technology = sensor_msgs::BatteryState::POWER_SUPPLY_TECHNOLOGY_LIPO;
    battery.present = true;
    battery_pub_.publish(battery);
  }
  if (rc_.due(t))
  {
    // Nobody touches the RC: roll, pitch, yaw, throttle centred; mode and gear not modelled.
    sensor_msgs::Joy rc;
    rc.header.stamp = now;
    rc.axes.assign(6, 0.0f);
    rc_pub_.publish(rc);
  }
  if (laser_.due(t))
  {
    sensor_msgs::Range range;
    range.header.stamp = now;
    range.header.frame_id = "laser_link";
    range.radiation_type = sensor_msgs::Range::INFRARED;
    const sim::LaserRangefinder::Config& laser = sim_->laser().config();
    range.field_of_view = static_cast<float>(laser.field_of_view_rad);
    range.min_range = static_cast<float>(laser.min_range_m);
    range.max_range = static_cast<float>(laser.max_range_m);
    range.range = static_cast<float>(sim_->readLaserRange());
    laser_pub_.publish(range);
  }
  if (ground_truth_.due(t))
    publishGroundTruth(now);
  if (velocity_.due(t))
  {
    // dji_sdk: the velocity in the ground ENU frame ("ground_ENU").
    geometry_msgs::Vector3Stamped velocity;
    velocity.header.stamp = now;
    velocity.header.frame_id = "ground_ENU";
    velocity.vector = toMsg(vehicle.state().velocity_mps);
    velocity_pub_.publish(velocity);
  }
  if (local_position_.due(t))
  {
    // dji_sdk: ENU metres from the local reference; here the take-off point (no GPS indoors).
    const Eigen::Vector3d p = vehicle.state().position_m - local_origin_m_;
    geometry_msgs::PointStamped position;
    position.header.stamp = now;
    position.header.frame_id = "local";
    position.point.x = p.x();
    position.point.y = p.y();
    position.point.z = p.z();
    local_position_pub_.publish(position);
  }
  if (sim_status_.due(t))
    publishStatus(now);
  if (stereo_camera_ && camera_.due(t))
    captureStereo(now);
}

void M100SimNode::captureStereo(const ros::Time& stamp)
{
  // The true pose: the camera sees the world, not the estimator's belief about it.
  const sim::QuadrotorModel& vehicle = sim_->vehicle();
  Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
  T_M_B.translation() = vehicle.state().position_m;
  T_M_B.linear() = vehicle.orientation().toRotationMatrix();
  stereo_camera_->capture(stamp, T_M_B, vehicle.state().velocity_mps,
                          vehicle.angularVelocityBody());
}

void M100SimNode::publishGroundTruth(const ros::Time& stamp)
{
  const sim::QuadrotorModel& vehicle = sim_->vehicle();
  const sim::QuadrotorModel::State& s = vehicle.state();
  const Eigen::Quaterniond q = vehicle.orientation();
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = "map";
  odom.child_frame_id = "base_link";
  odom.pose.pose.position.x = s.position_m.x();
  odom.pose.pose.position.y = s.position_m.y();
  odom.pose.pose.position.z = s.position_m.z();
  odom.pose.pose.orientation = toMsg(q);
  // nav_msgs/Odometry: the twist is expressed in child_frame_id.
  odom.twist.twist.linear = toMsg(q.conjugate() * s.velocity_mps);
  odom.twist.twist.angular = toMsg(vehicle.angularVelocityBody());
  ground_truth_pub_.publish(odom);
}

void M100SimNode::publishStatus(const ros::Time& stamp)
{
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = stamp;
  diagnostic_msgs::DiagnosticStatus status;
  status.name = "m100_sim: autopilot link";
  status.hardware_id = "m100_sim";
  status.level = setpoints_not_holder_ > 0 ? diagnostic_msgs::DiagnosticStatus::WARN
                                           : diagnostic_msgs::DiagnosticStatus::OK;
  status.message = authority_holder_.empty() ? "no control authority"
                                             : "control authority held by " + authority_holder_;
  const auto add = [&status](const std::string& key, const std::string& value)
  {
    diagnostic_msgs::KeyValue entry;
    entry.key = key;
    entry.value = value;
    status.values.push_back(entry);
  };
  add("authority_holder", authority_holder_);
  add("setpoints_accepted", std::to_string(setpoints_accepted_));
  add("setpoints_clamped", std::to_string(sim_->autopilot().clampedCount()));
  add("setpoints_refused", std::to_string(setpoints_refused_));
  add("setpoints_from_others", std::to_string(setpoints_not_holder_));
  array.status.push_back(status);
  sim_status_pub_.publish(array);
}

void M100SimNode::onSetpoint(const ros::MessageEvent<const sensor_msgs::Joy>& event)
{
  const sensor_msgs::Joy::ConstPtr msg = event.getConstMessage();
  const std::string& publisher = event.getPublisherName();
  // Without any holder the autopilot itself ignores the setpoint (no authority).
  if (!authority_holder_.empty() && publisher != authority_holder_)
  {
    ++setpoints_not_holder_;
    ROS_WARN_THROTTLE(1.0,
                      "m100_sim: setpoint from %s refused: the control authority is held by %s "
                      "(%lu refused)",
                      publisher.c_str(), authority_holder_.c_str(),
                      static_cast<unsigned long>(setpoints_not_holder_));
    return;
  }
  if (msg->axes.size() < 5)
  {
    logRejection("setpoint refused: axes must be [x, y, z, yaw, flag]");
    return;
  }
  if (!(msg->axes[4] >= 0.0f && msg->axes[4] <= 255.0f))
  {
    logRejection("setpoint refused: flag (axes[4]) must be in [0, 255]");
    return;
  }
  sim::GenericSetpoint setpoint;
  setpoint.x = msg->axes[0];
  setpoint.y = msg->axes[1];
  setpoint.z = msg->axes[2];
  setpoint.yaw = msg->axes[3];
  setpoint.flag = static_cast<std::uint8_t>(msg->axes[4]);  // dji_sdk casts the float to uint8
  const sim::SetpointResult result = sim_->submitSetpoint(setpoint);
  if (result.outcome != sim::SetpointOutcome::kAccepted)
  {
    ++setpoints_refused_;
    logRejection(std::string("setpoint ") + sim::toString(result.outcome) + ": " + result.reason);
    return;
  }
  ++setpoints_accepted_;
  if (!result.clamped.empty())
    ROS_WARN_THROTTLE(1.0, "m100_sim: setpoint beyond the M100's limits: %s (%lu clamped so far)",
                      result.clamped.c_str(),
                      static_cast<unsigned long>(sim_->autopilot().clampedCount()));
}

void M100SimNode::logRejection(const std::string& reason)
{
  if (reason == last_rejection_ && sim_->time() - last_rejection_log_s_ < 1.0)
    return;
  ROS_WARN_STREAM("m100_sim: " << reason);
  last_rejection_ = reason;
  last_rejection_log_s_ = sim_->time();
}

bool M100SimNode::onAuthority(
    ros::ServiceEvent<SDKControlAuthority::Request, SDKControlAuthority::Response>& event)
{
  const SDKControlAuthority::Request& req = event.getRequest();
  const std::string& caller = event.getCallerName();
  const bool obtain = req.control_enable == req.REQUEST_CONTROL;
  sim::Ack ack;
  if (!authority_holder_.empty() && caller != authority_holder_)
    ack = sim::Ack{false,
                   "control authority held by " + authority_holder_ + ": " +
                       (obtain ? "request" : "release") + " from " + caller + " refused",
                   sim::AckCode::kAuthorityHeld};
  else
  {
    ack = sim_->setControlAuthority(obtain);
    if (ack.result)
      authority_holder_ = obtain ? caller : "";
    ack.message += " (" + caller + ")";
  }
  if (ack.result)
    ROS_INFO_STREAM("m100_sim: " << ack.message);
  else
    ROS_WARN_STREAM("m100_sim: " << ack.message);
  fillAck(ack, kCmdIdAuthority, &event.getResponse());
  return true;
}

bool M100SimNode::onTask(DroneTaskControl::Request& req, DroneTaskControl::Response& res)
{
  sim::Ack ack;
  if (req.task == req.TASK_TAKEOFF || req.task == req.TASK_LAND || req.task == req.TASK_GOHOME)
    ack = sim_->startTask(static_cast<sim::Task>(req.task));
  else
    ack = sim::Ack{false, "unknown task " + std::to_string(req.task), sim::AckCode::kUnknownTask};
  if (ack.result)
    ROS_INFO_STREAM("m100_sim: task " << static_cast<int>(req.task) << ": " << ack.message);
  else
    ROS_WARN_STREAM("m100_sim: task " << static_cast<int>(req.task) << " refused: " << ack.message);
  fillAck(ack, kCmdIdTask, &res);
  return true;
}

bool M100SimNode::onArm(DroneArmControl::Request& req, DroneArmControl::Response& res)
{
  const sim::Ack ack = sim_->setArmed(req.arm == req.ARM_COMMAND);
  ROS_INFO_STREAM("m100_sim: " << ack.message);
  fillAck(ack, kCmdIdArm, &res);
  return true;
}

}  // namespace ros_glue
}  // namespace surface_teleop
