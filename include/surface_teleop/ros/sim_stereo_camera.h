// The simulated stereo camera of m100_sim: renders the warehouse from the vehicle's true pose
// composed with the URDF's rig, and publishes /stereo/{left,right}/image_raw (mono8) and
// /stereo/{left,right}/camera_info with one stamp per pair, plus the ground-truth depth of the
// left camera on /sim/ground_truth/stereo_depth (32FC1).
//
// Rendering never stalls the physics loop: capture() only hands the pose to a worker thread
// and returns; a frame that falls due while the previous one is still rendering is skipped
// (counted and reported). Nothing is rendered while nobody subscribes to the images or the
// depth: only the camera_info pair goes out then. capture() must be called from one thread.
//
// Fault injection for tests: a std_msgs/Float64 of D seconds on /sim/camera_blackout makes the
// pair black for the next D seconds of sim time (a lens cap, the lights going out).
#pragma once

#include "surface_teleop/ros/param_reader.h"
#include "surface_teleop/sim/stereo_renderer.h"

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Float64.h>

#include <Eigen/Geometry>

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace surface_teleop
{
namespace ros_glue
{
class SimStereoCamera
{
public:
  struct Config
  {
    bool enabled = true;
    double rate_hz = 20.0;  // paper, Section III
    // A path, or package://surface_teleop/config/scenes/<name>.yaml.
    std::string scene_file = "package://surface_teleop/config/scenes/warehouse.yaml";
    // Entry of the scene file's `origins`: where the map frame sits in the warehouse.
    std::string scene_origin = "cylinder";
    // Global shutter open time ending at the stamp; motion blur integrates over it.
    double exposure_time_s = 0.005;
    sim::StereoRig rig;
    sim::StereoRenderer::Config renderer;
  };

  // Reads camera/* from the node's private parameters (defaults: the struct's) and checks
  // them; throws ParameterError naming the bad one.
  static Config readConfig(const ParamReader& params, double physics_rate_hz);

  // Loads the scene and starts the worker; throws ParameterError when the scene file is bad.
  SimStereoCamera(ros::NodeHandle nh, const Config& config, const ParamReader& params);
  ~SimStereoCamera();
  SimStereoCamera(const SimStereoCamera&) = delete;
  SimStereoCamera& operator=(const SimStereoCamera&) = delete;

  // A frame is due at `stamp`: the vehicle's true pose T_M_B, its velocity in the map frame
  // and its angular velocity in base_link (to place the shutter's opening).
  void capture(const ros::Time& stamp, const Eigen::Isometry3d& T_M_B,
               const Eigen::Vector3d& velocity_M_mps,
               const Eigen::Vector3d& angular_velocity_B_rad_s);

  std::uint64_t framesSkipped() const;
  const Config& config() const
  {
    return config_;
  }

private:
  struct Job
  {
    ros::Time stamp;
    Eigen::Isometry3d T_M_L_open, T_M_L_close;
    bool depth_wanted = false;
    bool black = false;
  };

  void run();
  void publishInfo(const ros::Time& stamp);
  void onBlackout(const std_msgs::Float64& duration_s);

  Config config_;
  std::unique_ptr<sim::StereoRenderer> renderer_;
  sensor_msgs::CameraInfo left_info_, right_info_;
  ros::Publisher left_image_pub_, right_image_pub_, left_info_pub_, right_info_pub_, depth_pub_;
  ros::Subscriber blackout_sub_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool has_job_ = false;
  bool busy_ = false;
  bool stop_ = false;
  Job job_;
  std::uint64_t skipped_ = 0;
  ros::Time blackout_until_;
  std::thread worker_;
};

}  // namespace ros_glue
}  // namespace surface_teleop
