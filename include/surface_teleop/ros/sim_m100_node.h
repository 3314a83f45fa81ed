// ROS face of the simulated M100: speaks DJI's dji_sdk ROS API (ARCHITECTURE.md section 5),
// publishes ground truth, /clock and the stereo pair, and steps sim::M100Sim on a wall-clock
// timer scaled by real_time_factor. All callbacks run on one spinner thread; not thread-safe
// otherwise. The stereo camera renders on its own thread (see sim_stereo_camera.h).
#pragma once

#include "surface_teleop/DroneArmControl.h"
#include "surface_teleop/DroneTaskControl.h"
#include "surface_teleop/SDKControlAuthority.h"
#include "surface_teleop/ros/sim_stereo_camera.h"
#include "surface_teleop/sim/m100_sim.h"

#include <ros/ros.h>
#include <sensor_msgs/Joy.h>

#include <memory>
#include <string>

namespace surface_teleop
{
namespace ros_glue
{
class M100SimNode
{
public:
  // Publication rates (sim time) and the pacing of the simulation.
  struct Rates
  {
    double real_time_factor = 1.0;  // sim seconds per wall second
    double clock_rate_hz = 400.0;
    double imu_rate_hz = 100.0;  // also /dji_sdk/attitude (M100: 100 Hz)
    double height_rate_hz = 50.0;
    double flight_status_rate_hz = 50.0;
    double battery_rate_hz = 10.0;
    double rc_rate_hz = 50.0;
    double laser_rate_hz = 50.0;
    double ground_truth_rate_hz = 100.0;
    double velocity_rate_hz = 50.0;        // /dji_sdk/velocity (dji_sdk 3.8: 50 Hz)
    double local_position_rate_hz = 50.0;  // /dji_sdk/local_position (50 Hz)
    double sim_status_rate_hz = 1.0;       // ~status
  };

  // Reads and checks every parameter; throws ParameterError naming a bad one.
  M100SimNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

private:
  // A publication due every period_s of sim time.
  struct Schedule
  {
    double period_s = 0.0;
    double next_s = 0.0;
    bool due(double now_s);
  };

  void onWallTimer(const ros::WallTimerEvent& event);
  void publishDue();
  void publishGroundTruth(const ros::Time& stamp);
  void captureStereo(const ros::Time& stamp);
  void publishStatus(const ros::Time& stamp);
  // Only the node that obtained the control authority may send setpoints (a real autopilot
  // link has one owner): others are refused, logged and counted.
  void onSetpoint(const ros::MessageEvent<const sensor_msgs::Joy>& event);
  bool onAuthority(
      ros::ServiceEvent<SDKControlAuthority::Request, SDKControlAuthority::Response>& event);
  bool onTask(DroneTaskControl::Request& req, DroneTaskControl::Response& res);
  bool onArm(DroneArmControl::Request& req, DroneArmControl::Response& res);
  ros::Time stamp() const;
  // Logs at most once per second of sim time for the same reason.
  void logRejection(const std::string& reason);

  ros::NodeHandle nh_;
  Rates rates_;
  std::unique_ptr<sim::M100Sim> sim_;

  ros::Publisher clock_pub_, imu_pub_, attitude_pub_, height_pub_, status_pub_, battery_pub_,
      rc_pub_, laser_pub_, ground_truth_pub_, velocity_pub_, local_position_pub_, sim_status_pub_;
  ros::Subscriber setpoint_sub_;
  ros::ServiceServer authority_srv_, task_srv_, arm_srv_;
  ros::WallTimer timer_;

  Schedule clock_, imu_, height_, status_, battery_, rc_, laser_, ground_truth_, camera_, velocity_,
      local_position_, sim_status_;
  // Null when camera/enabled is false.
  std::unique_ptr<SimStereoCamera> stereo_camera_;
  ros::WallTime wall_start_;
  double sim_start_s_ = 0.0;
  std::string last_rejection_;
  double last_rejection_log_s_ = -1e9;
  Eigen::Vector3d local_origin_m_ = Eigen::Vector3d::Zero();  // the take-off point, in map
  std::string authority_holder_;                              // caller id; empty: nobody
  std::uint64_t setpoints_accepted_ = 0, setpoints_refused_ = 0, setpoints_not_holder_ = 0;
};

}  // namespace ros_glue
}  // namespace surface_teleop
