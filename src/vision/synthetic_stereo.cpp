#include "surface_teleop/vision/synthetic_stereo.h"

#include "surface_teleop/vision/elas_matcher.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surface_teleop
{
namespace vision
{
namespace
{
constexpr double kNoHit = std::numeric_limits<double>::infinity();

double latticeValue(int64_t x, int64_t y, uint32_t seed)
{
  uint64_t h = static_cast<uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
               static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^ seed * 0x165667B19E3779F9ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return static_cast<double>(h & 0xFFFFFF) / static_cast<double>(0xFFFFFF);
}

// Bilinear value noise, in [0, 1].
double valueNoise(double x, double y, uint32_t seed)
{
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx);
  const int64_t iy = static_cast<int64_t>(fy);
  const double tx = x - fx;
  const double ty = y - fy;
  const double a = latticeValue(ix, iy, seed);
  const double b = latticeValue(ix + 1, iy, seed);
  const double c = latticeValue(ix, iy + 1, seed);
  const double d = latticeValue(ix + 1, iy + 1, seed);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

double textureGray(const SyntheticTexture& t, double s, double r)
{
  const double n = 0.5 * valueNoise(s / t.cell_m, r / t.cell_m, t.seed) +
                   0.3 * valueNoise(s / (4 * t.cell_m), r / (4 * t.cell_m), t.seed + 1) +
                   0.2 * valueNoise(s / (16 * t.cell_m), r / (16 * t.cell_m), t.seed + 2);
  return t.mean_gray + t.contrast * 220.0 * (n - 0.5);
}

struct Hit
{
  double t = kNoHit;
  double gray = 0.0;
};

// Nearest surface along origin + t * dir (dir.z() == 1, so t is the depth).
Hit castRay(const SyntheticSceneConfig& scene, const Eigen::Vector3d& origin,
            const Eigen::Vector3d& dir, bool shade)
{
  Hit hit;
  for (const SyntheticPlane& plane : scene.planes)
  {
    const Eigen::Vector3d n = plane.normal.normalized();
    const double denom = n.dot(dir);
    if (std::abs(denom) < 1e-12)
    {
      continue;
    }
    const double t = n.dot(plane.point_m - origin) / denom;
    if (t > 1e-6 && t < hit.t)
    {
      hit.t = t;
      if (shade)
      {
        // Texture coordinates in the plane: any orthonormal basis of it.
        const Eigen::Vector3d e1 = n.unitOrthogonal();
        const Eigen::Vector3d e2 = n.cross(e1);
        const Eigen::Vector3d x = origin + t * dir - plane.point_m;
        hit.gray = textureGray(plane.texture, x.dot(e1), x.dot(e2));
      }
    }
  }
  for (const SyntheticBox& box : scene.boxes)
  {
    double t_near = -kNoHit;
    double t_far = kNoHit;
    int axis = -1;
    for (int k = 0; k < 3; ++k)
    {
      if (std::abs(dir[k]) < 1e-12)
      {
        if (origin[k] < box.min_m[k] || origin[k] > box.max_m[k])
        {
          t_near = kNoHit;
        }
        continue;
      }
      double t0 = (box.min_m[k] - origin[k]) / dir[k];
      double t1 = (box.max_m[k] - origin[k]) / dir[k];
      if (t0 > t1)
      {
        std::swap(t0, t1);
      }
      if (t0 > t_near)
      {
        t_near = t0;
        axis = k;
      }
      t_far = std::min(t_far, t1);
    }
    if (axis >= 0 && t_near <= t_far && t_near > 1e-6 && t_near < hit.t)
    {
      hit.t = t_near;
      if (shade)
      {
        const Eigen::Vector3d x = origin + t_near * dir;
        hit.gray = textureGray(box.texture, x[(axis + 1) % 3], x[(axis + 2) % 3]);
      }
    }
  }
  return hit;
}

void renderView(const SyntheticSceneConfig& scene, const StereoCamera& camera, double origin_x,
                cv::Mat* image, cv::Mat* disparity)
{
  const StereoCameraConfig& c = camera.config();
  image->create(c.height_px, c.width_px, CV_8UC1);
  disparity->create(c.height_px, c.width_px, CV_32FC1);
  const Eigen::Vector3d origin(origin_x, 0.0, 0.0);
  const int s = std::max(1, scene.supersampling);
  for (int v = 0; v < c.height_px; ++v)
  {
    for (int u = 0; u < c.width_px; ++u)
    {
      double sum = 0.0;
      for (int j = 0; j < s; ++j)
      {
        for (int i = 0; i < s; ++i)
        {
          const double su = u - 0.5 + (i + 0.5) / s;
          const double sv = v - 0.5 + (j + 0.5) / s;
          const Eigen::Vector3d dir((su - c.cx_px) / c.fx_px, (sv - c.cy_px) / c.fy_px, 1.0);
          sum += castRay(scene, origin, dir, true).gray;
        }
      }
      image->at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(sum / (s * s));
      const Eigen::Vector3d dir((u - c.cx_px) / c.fx_px, (v - c.cy_px) / c.fy_px, 1.0);
      const double depth = castRay(scene, origin, dir, false).t;
      disparity->at<float>(v, u) = std::isfinite(depth)
                                       ? static_cast<float>(camera.disparityFromDepth(depth))
                                       : std::numeric_limits<float>::infinity();
    }
  }
}

}  // namespace

SyntheticStereoPair renderSyntheticPair(const SyntheticSceneConfig& scene)
{
  const StereoCamera camera(scene.camera);
  SyntheticStereoPair pair;
  renderView(scene, camera, 0.0, &pair.left, &pair.disparity_left);
  renderView(scene, camera, scene.camera.baseline_m, &pair.right, &pair.disparity_right);
  if (scene.noise_stddev > 0.0)
  {
    cv::RNG rng(scene.noise_seed);
    for (cv::Mat* image : {&pair.left, &pair.right})
    {
      cv::Mat noise(image->size(), CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_stddev);
      cv::Mat sum;
      image->convertTo(sum, CV_32F);
      sum += noise;
      sum.convertTo(*image, CV_8U);
    }
  }
  // A left pixel is half-occluded when the right camera, looking along its epipolar line,
  // sees a closer surface there.
  pair.occluded_left = cv::Mat::zeros(pair.left.size(), CV_8UC1);
  for (int v = 0; v < pair.left.rows; ++v)
  {
    for (int u = 0; u < pair.left.cols; ++u)
    {
      const float d = pair.disparity_left.at<float>(v, u);
      if (!std::isfinite(d))
      {
        continue;
      }
      const int u_right = static_cast<int>(std::lround(u - d));
      if (u_right >= 0 && u_right < pair.left.cols &&
          pair.disparity_right.at<float>(v, u_right) > d + 0.5f)
      {
        pair.occluded_left.at<uint8_t>(v, u) = 255;
      }
    }
  }
  return pair;
}

SyntheticSceneConfig wallAndBoxScene(const StereoCameraConfig& camera, double wall_depth_m,
                                     double slant_rad, double box_depth_m)
{
  SyntheticSceneConfig scene;
  scene.camera = camera;
  scene.planes[0].point_m = Eigen::Vector3d(0.0, 0.0, wall_depth_m);
  scene.planes[0].normal = Eigen::Vector3d(std::sin(slant_rad), 0.0, -std::cos(slant_rad));
  scene.planes[0].texture.cell_m = 0.006 * wall_depth_m;
  SyntheticBox box;
  const double half = 0.18 * box_depth_m;
  box.min_m = Eigen::Vector3d(-half, -half, box_depth_m);
  box.max_m = Eigen::Vector3d(half, half, box_depth_m + 2 * half);
  box.texture.cell_m = 0.006 * box_depth_m;
  box.texture.mean_gray = 110.0;
  box.texture.seed = 11;
  scene.boxes.push_back(box);
  return scene;
}

}  // namespace vision
}  // namespace surface_teleop
