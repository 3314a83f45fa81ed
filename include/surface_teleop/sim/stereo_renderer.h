// CPU renderer of the simulated stereo camera (paper, Section III): a rectified pinhole pair,
// 640x480 mono8, 100 deg horizontal field of view, 27 cm baseline, with ground-truth depth
// and optional sensor effects (noise, gain variation, optics and motion blur).
//
// Method: per view, a z-buffer rasteriser of the scene's planar faces (the inverse depth and
// the texture coordinates of a plane are affine in the pixel coordinates, so each pixel costs
// a few multiply-adds), then one shading pass per pixel over the visible face: mipmapped
// bilinear texture lookup times the face's light. Both views are rendered from their own
// centre, so the disparity is exactly fx * baseline / depth.
//
// One StereoRenderer must not be used by two threads at once (it owns its buffers and noise
// generator); several renderers may share one Scene.
#pragma once

#include "surface_teleop/sim/scene.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace sim
{
// The stereo rig of urdf/m100.urdf (stereo_rig_joint, stereo_{left,right}_joint, optical
// joints): the left optical frame in base_link and the baseline along its x axis.
// test/unit/sim_stereo_renderer_test.cpp checks these numbers against the URDF.
struct StereoRig
{
  Eigen::Vector3d left_optical_in_base_m = Eigen::Vector3d(0.16, 0.135, -0.06);
  double baseline_m = 0.27;
  // T_B_L: left optical frame (z forward, x right, y down) in base_link (FLU).
  Eigen::Isometry3d leftInBase() const;
  // T_L_R: right optical frame in the left one (rectified: a pure x translation).
  Eigen::Isometry3d rightInLeft() const;
};

class StereoRenderer
{
public:
  struct Config
  {
    int width_px = 640;
    int height_px = 480;
    double horizontal_fov_rad = 1.7453292519943295;  // 100 deg
    double baseline_m = 0.27;
    // Nothing closer than this along the optical axis is drawn.
    double near_clip_m = 0.05;
    // gray = 255 * gain * albedo * light (+ noise), clipped to [0, 255].
    double gain = 1.0;
    // Frame-to-frame relative standard deviation of the gain (auto-exposure hunting).
    double gain_jitter = 0.0;
    // Response of the right sensor relative to the left (two sensors never match exactly).
    double right_gain_ratio = 1.0;
    // Additive Gaussian read noise, gray levels (standard deviation).
    double noise_stddev_gray = 0.0;
    // Gaussian point spread of the lens, pixels (0: none); also softens aliased edges.
    double optical_blur_sigma_px = 0.0;
    // Sub-frames averaged over the exposure by render(open, close); 1 disables motion blur.
    int motion_blur_samples = 1;
    std::uint64_t seed = 1;
  };

  struct Intrinsics
  {
    double fx_px, fy_px, cx_px, cy_px;  // square pixels, principal point at the centre
  };

  struct Frame
  {
    cv::Mat left;           // CV_8UC1
    cv::Mat right;          // CV_8UC1
    cv::Mat depth_left_m;   // CV_32FC1, along the optical axis; +inf where nothing is hit
    cv::Mat depth_right_m;  // CV_32FC1
  };

  // Throws std::invalid_argument when validate(config) fails or scene is null.
  StereoRenderer(std::shared_ptr<const Scene> scene, const Config& config);

  const Config& config() const
  {
    return config_;
  }
  Intrinsics intrinsics() const
  {
    return intrinsics_;
  }

  // The pair seen with the left optical frame at T_M_L (map frame), shutter instantaneous.
  Frame render(const Eigen::Isometry3d& T_M_L);
  // The pair integrated while the left camera moves from T_M_L_open to T_M_L_close (global
  // shutter, motion_blur_samples sub-frames); the depth is the close pose's.
  Frame render(const Eigen::Isometry3d& T_M_L_open, const Eigen::Isometry3d& T_M_L_close);

  // One noiseless view from T_M_C: light reaching each pixel, CV_32FC1 in [0, 1+], and the
  // depth along the optical axis, CV_32FC1 (+inf: no surface).
  void renderView(const Eigen::Isometry3d& T_M_C, cv::Mat* radiance, cv::Mat* depth_m);

private:
  // A face as seen from the current view: inverse depth and texture coordinates as affine
  // functions of the pixel's normalised coordinates (x, y) = ((u - cx) / fx, (v - cy) / fy).
  struct ViewFace
  {
    float inv_z[3];  // 1/Z = inv_z . (x, y, 1)
    float tex_u[3];  // s = Z * tex_u . (x, y, 1) - tex_u0
    float tex_v[3];
    float tex_u0, tex_v0;
    float normal[3];        // in the camera frame, facing the camera
    float footprint_scale;  // texels per metre / fx
    float shade;
    const Texture* texture;
  };

  void rasterize(const Eigen::Isometry3d& T_M_C);
  void shade(cv::Mat* radiance, cv::Mat* depth_m) const;
  cv::Mat expose(const cv::Mat& radiance, double gain);

  std::shared_ptr<const Scene> scene_;
  Config config_;
  Intrinsics intrinsics_;
  std::vector<float> inv_z_buffer_;
  std::vector<int> face_buffer_;
  std::vector<ViewFace> view_faces_;
  std::vector<Eigen::Vector3d> polygon_, clipped_;
  std::vector<float> noise_table_;
  std::mt19937_64 rng_;
};

// Empty when valid, else the first bad field and why ("baseline_m must be > 0 (got 0)").
std::string validate(const StereoRenderer::Config& config);

}  // namespace sim
}  // namespace surface_teleop
