#include "surface_teleop/ros/sim_stereo_camera.h"

#include "surface_teleop/ros/image_conversions.h"

#include "surface_teleop/sim/scene.h"

#include <ros/package.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <opencv2/core/utility.hpp>

#include <sstream>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
sensor_msgs::CameraInfo cameraInfo(const sim::StereoRenderer::Intrinsics& k, int width, int height,
                                   double baseline_m, const std::string& frame_id, bool right)
{
  sensor_msgs::CameraInfo info;
  info.header.frame_id = frame_id;
  info.width = static_cast<std::uint32_t>(width);
  info.height = static_cast<std::uint32_t>(height);
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);  // rectified images
  info.K = {k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0};
  info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  // Rectified pair: the right projection carries Tx = -fx * baseline (image_geometry's
  // convention), so that disparity = fx * baseline / depth.
  const double tx = right ? -k.fx_px * baseline_m : 0.0;
  info.P = {k.fx_px, 0.0, k.cx_px, tx, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0};
  return info;
}

[[noreturn]] void fail(const ParamReader& params, const std::string& name, const std::string& why)
{
  throw ParameterError("invalid parameter " + params.resolved(name) + ": " + why);
}

// "package://pkg/relative/path" names a file of a package, wherever it is installed; any
// other name is a plain path. Empty when the package is unknown.
std::string resolveSceneFile(const std::string& name)
{
  const std::string scheme = "package://";
  if (name.compare(0, scheme.size(), scheme) != 0)
    return name;
  const std::string rest = name.substr(scheme.size());
  const size_t slash = rest.find('/');
  const std::string package_path = ros::package::getPath(rest.substr(0, slash));
  if (package_path.empty() || slash == std::string::npos)
    return std::string();
  return package_path + rest.substr(slash);
}

// The pose at the shutter's opening, exposure_s before T_M_B, from the current velocities.
Eigen::Isometry3d poseBefore(const Eigen::Isometry3d& T_M_B, const Eigen::Vector3d& v_M,
                             const Eigen::Vector3d& omega_B, double exposure_s)
{
  Eigen::Isometry3d T = T_M_B;
  T.translation() -= v_M * exposure_s;
  const double angle = omega_B.norm() * exposure_s;
  if (angle > 0.0)
    T.linear() =
        T_M_B.rotation() * Eigen::AngleAxisd(-angle, omega_B.normalized()).toRotationMatrix();
  return T;
}
}  // namespace

SimStereoCamera::Config SimStereoCamera::readConfig(const ParamReader& p, double physics_rate_hz)
{
  Config c;
  // The sensor effects a real pair of global-shutter cameras shows (the renderer's own
  // defaults are the ideal camera the tests use).
  c.renderer.noise_stddev_gray = 1.5;
  c.renderer.gain_jitter = 0.02;
  c.renderer.right_gain_ratio = 0.97;
  c.renderer.optical_blur_sigma_px = 0.5;
  c.renderer.baseline_m = c.rig.baseline_m;

  p.read("camera/enabled", &c.enabled);
  p.read("camera/rate_hz", &c.rate_hz);
  p.read("camera/scene_file", &c.scene_file);
  p.read("camera/scene_origin", &c.scene_origin);
  p.read("camera/exposure_time_s", &c.exposure_time_s);
  sim::StereoRenderer::Config& r = c.renderer;
  p.read("camera/width_px", &r.width_px);
  p.read("camera/height_px", &r.height_px);
  double hfov_deg = r.horizontal_fov_rad * 180.0 / M_PI;
  p.read("camera/horizontal_fov_deg", &hfov_deg);
  r.horizontal_fov_rad = hfov_deg * M_PI / 180.0;
  p.read("camera/near_clip_m", &r.near_clip_m);
  p.read("camera/gain", &r.gain);
  p.read("camera/gain_jitter", &r.gain_jitter);
  p.read("camera/right_gain_ratio", &r.right_gain_ratio);
  p.read("camera/noise_stddev_gray", &r.noise_stddev_gray);
  p.read("camera/optical_blur_sigma_px", &r.optical_blur_sigma_px);
  p.read("camera/motion_blur_samples", &r.motion_blur_samples);
  int seed = static_cast<int>(r.seed);
  p.read("camera/seed", &seed);
  if (seed < 0)
    fail(p, "camera/seed", "must be >= 0");
  r.seed = static_cast<std::uint64_t>(seed);

  if (!c.enabled)
    return c;
  if (!(c.rate_hz > 0.0 && c.rate_hz <= physics_rate_hz))
  {
    std::ostringstream why;
    why << "must be in (0, physics_rate_hz = " << physics_rate_hz << "] (got " << c.rate_hz << ")";
    fail(p, "camera/rate_hz", why.str());
  }
  if (!(c.exposure_time_s >= 0.0 && c.exposure_time_s < 1.0 / c.rate_hz))
    fail(p, "camera/exposure_time_s", "must be in [0, 1 / rate_hz)");
  if (c.scene_file.empty())
    fail(p, "camera/scene_file", "must name a scene YAML file when the camera is enabled");
  const std::string error = sim::validate(r);
  if (!error.empty())
  {
    // The renderer names its field: map it back to the parameter's name.
    const std::string field = error.substr(0, error.find(' '));
    const std::string name =
        field == "horizontal_fov_rad" ? "camera/horizontal_fov_deg" : "camera/" + field;
    fail(p, name, error.substr(error.find(' ') + 1));
  }
  return c;
}

SimStereoCamera::SimStereoCamera(ros::NodeHandle nh, const Config& config,
                                 const ParamReader& params)
  : config_(config)
{
  std::shared_ptr<const sim::Scene> scene;
  try
  {
    const std::string path = resolveSceneFile(config_.scene_file);
    if (path.empty())
      fail(params, "camera/scene_file", "unknown package in '" + config_.scene_file + "'");
    scene = std::make_shared<const sim::Scene>(sim::loadScene(path, config_.scene_origin));
  }
  catch (const sim::SceneError& e)
  {
    fail(params, "camera/scene_file", e.what());
  }
  // The render budget is one core: OpenCV's blur must not spread over the others.
  cv::setNumThreads(1);
  renderer_ = std::make_unique<sim::StereoRenderer>(scene, config_.renderer);
  const sim::StereoRenderer::Intrinsics k = renderer_->intrinsics();
  left_info_ = cameraInfo(k, config_.renderer.width_px, config_.renderer.height_px,
                          config_.renderer.baseline_m, "stereo_left_optical", false);
  right_info_ = cameraInfo(k, config_.renderer.width_px, config_.renderer.height_px,
                           config_.renderer.baseline_m, "stereo_right_optical", true);

  left_image_pub_ = nh.advertise<sensor_msgs::Image>("/stereo/left/image_raw", 2);
  right_image_pub_ = nh.advertise<sensor_msgs::Image>("/stereo/right/image_raw", 2);
  left_info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("/stereo/left/camera_info", 10);
  right_info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("/stereo/right/camera_info", 10);
  depth_pub_ = nh.advertise<sensor_msgs::Image>("/sim/ground_truth/stereo_depth", 2);
  blackout_sub_ = nh.subscribe("/sim/camera_blackout", 10, &SimStereoCamera::onBlackout, this);
  worker_ = std::thread(&SimStereoCamera::run, this);
  ROS_INFO_STREAM("m100_sim: stereo camera "
                  << config_.renderer.width_px << "x" << config_.renderer.height_px << " at "
                  << config_.rate_hz << " Hz, scene " << config_.scene_file << " (origin '"
                  << config_.scene_origin << "', " << scene->faces().size() << " faces)");
}

SimStereoCamera::~SimStereoCamera()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  worker_.join();
}

std::uint64_t SimStereoCamera::framesSkipped() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return skipped_;
}

void SimStereoCamera::onBlackout(const std_msgs::Float64& duration_s)
{
  if (!(duration_s.data >= 0.0 && duration_s.data <= 3600.0))
  {
    ROS_WARN("m100_sim: camera blackout of %f s refused: must be in [0, 3600] s", duration_s.data);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  blackout_until_ = ros::Time::now() + ros::Duration(duration_s.data);
  ROS_WARN("m100_sim: stereo camera black for %.2f s (fault injection)", duration_s.data);
}

void SimStereoCamera::publishInfo(const ros::Time& stamp)
{
  auto left = boost::make_shared<sensor_msgs::CameraInfo>(left_info_);
  auto right = boost::make_shared<sensor_msgs::CameraInfo>(right_info_);
  left->header.stamp = stamp;
  right->header.stamp = stamp;
  left_info_pub_.publish(left);
  right_info_pub_.publish(right);
}

void SimStereoCamera::capture(const ros::Time& stamp, const Eigen::Isometry3d& T_M_B,
                              const Eigen::Vector3d& velocity_M_mps,
                              const Eigen::Vector3d& angular_velocity_B_rad_s)
{
  const bool images_wanted =
      left_image_pub_.getNumSubscribers() > 0 || right_image_pub_.getNumSubscribers() > 0;
  const bool depth_wanted = depth_pub_.getNumSubscribers() > 0;
  if (!images_wanted && !depth_wanted)
  {
    publishInfo(stamp);
    return;
  }
  const Eigen::Isometry3d T_B_L = config_.rig.leftInBase();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (busy_ || has_job_)
    {
      ++skipped_;
      ROS_WARN_STREAM_THROTTLE(10.0, "m100_sim: stereo frame skipped, the renderer is late ("
                                         << skipped_ << " skipped so far)");
      return;
    }
    job_.stamp = stamp;
    job_.T_M_L_close = T_M_B * T_B_L;
    job_.T_M_L_open =
        poseBefore(T_M_B, velocity_M_mps, angular_velocity_B_rad_s, config_.exposure_time_s) *
        T_B_L;
    job_.depth_wanted = depth_wanted;
    job_.black = stamp < blackout_until_;
    has_job_ = true;
  }
  wake_.notify_one();
}

void SimStereoCamera::run()
{
  for (;;)
  {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || has_job_; });
      if (stop_)
        return;
      job = job_;
      has_job_ = false;
      busy_ = true;
    }
    sim::StereoRenderer::Frame frame = renderer_->render(job.T_M_L_open, job.T_M_L_close);
    if (job.black)
    {
      frame.left.setTo(0);
      frame.right.setTo(0);
    }
    left_image_pub_.publish(toImageMessage(frame.left, job.stamp, left_info_.header.frame_id));
    right_image_pub_.publish(toImageMessage(frame.right, job.stamp, right_info_.header.frame_id));
    publishInfo(job.stamp);
    if (job.depth_wanted)
      depth_pub_.publish(toImageMessage(frame.depth_left_m, job.stamp, left_info_.header.frame_id));
    std::lock_guard<std::mutex> lock(mutex_);
    busy_ = false;
  }
}

}  // namespace ros_glue
}  // namespace surface_teleop
