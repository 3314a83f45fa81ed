// Synthetic rectified stereo pairs with exact ground truth, for the matcher's tests and the
// depth benchmark: textured planes and axis-aligned boxes, ray cast from both cameras of a
// StereoCamera, so that both views see the same surface texture. Pure functions, thread-safe.
#pragma once

#include "surface_teleop/vision/disparity_metrics.h"
#include "surface_teleop/vision/stereo_camera.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace surface_teleop
{
namespace vision
{
// Texture: value noise in surface coordinates, three octaves (texture_cell_m, x4, x16),
// around a mean gray level; contrast 1 spans most of [0, 255], 0 is a blank surface.
struct SyntheticTexture
{
  double mean_gray = 128.0;
  double contrast = 1.0;
  double cell_m = 0.01;
  uint32_t seed = 1;
};

struct SyntheticPlane
{
  Eigen::Vector3d point_m = Eigen::Vector3d(0.0, 0.0, 4.0);  // left optical frame
  Eigen::Vector3d normal = Eigen::Vector3d(0.0, 0.0, -1.0);
  SyntheticTexture texture;
};

struct SyntheticBox
{
  Eigen::Vector3d min_m = Eigen::Vector3d(-0.3, -0.3, 1.5);
  Eigen::Vector3d max_m = Eigen::Vector3d(0.3, 0.3, 2.1);
  SyntheticTexture texture;
};

struct SyntheticSceneConfig
{
  StereoCameraConfig camera;
  std::vector<SyntheticPlane> planes{SyntheticPlane()};
  std::vector<SyntheticBox> boxes;
  // Rays per pixel along each axis (anti-aliasing, as a real lens integrates).
  int supersampling = 2;
  // Standard deviation of the Gaussian noise added to each image, gray levels.
  double noise_stddev = 0.0;
  uint32_t noise_seed = 7;
};

struct SyntheticStereoPair
{
  cv::Mat left;             // CV_8UC1
  cv::Mat right;            // CV_8UC1
  cv::Mat disparity_left;   // CV_32FC1, pixels; +inf where the ray hits nothing
  cv::Mat disparity_right;  // CV_32FC1, disparity of the surface each right pixel sees
  cv::Mat occluded_left;    // CV_8UC1, 255 where the left pixel is hidden from the right
                            // camera by a closer surface (a half-occlusion)
};

// Throws std::invalid_argument on an invalid camera.
SyntheticStereoPair renderSyntheticPair(const SyntheticSceneConfig& scene);

// A wall at wall_depth_m, turned by slant_rad about the vertical axis, with a box in front
// of it whose front face is at box_depth_m; both textured.
SyntheticSceneConfig wallAndBoxScene(const StereoCameraConfig& camera, double wall_depth_m,
                                     double slant_rad, double box_depth_m);

}  // namespace vision
}  // namespace surface_teleop
