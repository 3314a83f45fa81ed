// What the on-board camera sees of a scene from a pose, as the cylinder_detector node gets it:
// pairs rendered by the simulator's camera (config/m100_sim.yaml's sensor effects), matched by
// the stereo_depth node's matcher (robotics preset, 95 px), reprojected and accumulated in the
// map frame. Shared by detection_rendered_scenes_test and bench_detector.
#pragma once

#include "surface_teleop/sim/scene.h"
#include "surface_teleop/sim/stereo_renderer.h"
#include "surface_teleop/vision/elas_matcher.h"
#include "surface_teleop/vision/stereo_camera.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>

namespace surface_teleop
{
namespace detection
{
struct RenderedView
{
  pcl::PointCloud<pcl::PointXYZ> cloud_M;
  Eigen::Vector3d sensor_M;
  Eigen::Vector3d forward_M;
};

// `frames` pairs from the vehicle at `base_M` with heading `yaw_rad` (the landed MAV of
// config/scenarios/cylinder.yaml by default) in `scene_file` placed at `origin`. `seed` draws the
// camera's noise: two seeds give two independent sets of frames from the same pose.
inline RenderedView renderView(const std::string& scene_file, int frames = 4,
                               const Eigen::Vector3d& base_M = Eigen::Vector3d(-7.0, 0.0, 0.148),
                               double yaw_rad = 0.0, const std::string& origin = "cylinder",
                               std::uint64_t seed = 1)
{
  auto scene = std::make_shared<const sim::Scene>(sim::loadScene(scene_file, origin));
  sim::StereoRenderer::Config camera_config;  // config/m100_sim.yaml's camera block
  camera_config.noise_stddev_gray = 1.5;
  camera_config.gain_jitter = 0.02;
  camera_config.right_gain_ratio = 0.97;
  camera_config.optical_blur_sigma_px = 0.5;
  camera_config.seed = seed;
  sim::StereoRenderer renderer(scene, camera_config);
  const sim::StereoRenderer::Intrinsics k = renderer.intrinsics();
  vision::StereoCameraConfig model;
  model.fx_px = k.fx_px;
  model.fy_px = k.fy_px;
  model.cx_px = k.cx_px;
  model.cy_px = k.cy_px;
  model.baseline_m = camera_config.baseline_m;
  const vision::StereoCamera camera(model);
  vision::ElasConfig matcher_config = vision::ElasConfig::fromPreset(vision::ElasPreset::kRobotics);
  matcher_config.disp_max_px = 95;  // the stereo_depth node's
  vision::ElasMatcher matcher(matcher_config);

  Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
  T_M_B.translation() = base_M;
  T_M_B.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d T_M_L = T_M_B * sim::StereoRig().leftInBase();
  RenderedView view;
  for (int i = 0; i < frames; ++i)
  {
    const sim::StereoRenderer::Frame frame = renderer.render(T_M_L);
    const cv::Mat disparity = matcher.match(frame.left, frame.right);
    for (const Eigen::Vector3f& p_L : camera.reprojectImage(disparity, 0.3, 15.0))
    {
      const Eigen::Vector3d p_M = T_M_L * p_L.cast<double>();
      view.cloud_M.push_back(pcl::PointXYZ(static_cast<float>(p_M.x()), static_cast<float>(p_M.y()),
                                           static_cast<float>(p_M.z())));
    }
  }
  view.sensor_M = T_M_L.translation();
  view.forward_M = T_M_L.linear().col(2);
  return view;
}

}  // namespace detection
}  // namespace surface_teleop
