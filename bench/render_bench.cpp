// CPU time to render one stereo pair (both 640x480 images and their depth) of the warehouse on
// one core, from viewpoints of the three missions, with the sensor effects of
// config/m100_sim.yaml. Budget (issue 4): under 25 ms per pair, median.
//   bench_render [--repeats N] [--png DIR]   (DIR: left images and depth of one view each)
#include "surface_teleop/sim/stereo_renderer.h"
#include "thread_cpu_time.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

using namespace surface_teleop::sim;

namespace
{
using surface_teleop::bench::threadCpuMs;

struct View
{
  double x, y, z, yaw;  // vehicle in the mission's map frame
};

Eigen::Isometry3d leftCamera(const View& v)
{
  Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
  T_M_B.translation() = Eigen::Vector3d(v.x, v.y, v.z);
  T_M_B.linear() = Eigen::AngleAxisd(v.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T_M_B * StereoRig().leftInBase();
}

// Viewpoints on each mission's virtual surface, facing the structure as the controller's
// automatic orientation mode does, plus the take-off pose.
std::vector<View> views(const std::string& mission)
{
  std::vector<View> out;
  if (mission == "cylinder")
  {
    out.push_back({-7.0, 0.0, 0.3, 0.0});
    for (double z : {1.5, 4.5, 7.5})
      for (int k = 0; k < 8; ++k)
      {
        const double a = 2.0 * M_PI * k / 8;
        out.push_back({4.5 * std::cos(a), 4.5 * std::sin(a), z, a + M_PI});
      }
  }
  else if (mission == "plane")
  {
    out.push_back({-6.0, -2.0, 0.3, M_PI / 2});
    for (double z : {1.5, 3.5, 6.0})
      for (double x : {-9.0, -4.5, 0.0, 4.5, 9.0})
        out.push_back({x, 0.0, z, M_PI / 2});
  }
  else
  {
    out.push_back({-5.0, -6.0, 0.3, M_PI / 2});
    for (double x : {-8.0, -4.0, 0.0, 4.0, 8.0})
    {
      out.push_back({x, -4.0, 0.7, M_PI / 2});
      out.push_back({x, -3.2, 2.3, M_PI / 2});
      out.push_back({x, 0.0, 3.5, 0.0});  // on the top plane the rig looks along the axis
      out.push_back({x, 3.2, 2.3, -M_PI / 2});
    }
  }
  return out;
}

double median(std::vector<double> v)
{
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double percentile90(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(0.9 * v.size()))];
}
}  // namespace

int main(int argc, char** argv)
{
  int repeats = 5;
  std::string png_dir;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--png") && i + 1 < argc)
      png_dir = argv[++i];
  }
  cv::setNumThreads(1);  // the budget is for one core

  const std::string scene_file =
      std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/scenes/warehouse.yaml";
  // The sensor effects of config/m100_sim.yaml's camera block.
  StereoRenderer::Config config;
  config.noise_stddev_gray = 1.5;
  config.gain_jitter = 0.02;
  config.right_gain_ratio = 0.97;
  config.optical_blur_sigma_px = 0.5;

  std::printf("bench_render: %s, %dx%d, %.0f deg hfov, baseline %.2f m, one thread\n",
              scene_file.c_str(), config.width_px, config.height_px,
              config.horizontal_fov_rad * 180.0 / M_PI, config.baseline_m);
  std::vector<double> all_ms;
  for (const std::string mission : {"cylinder", "plane", "tunnel"})
  {
    const auto t_load = std::chrono::steady_clock::now();
    auto scene = std::make_shared<const Scene>(loadScene(scene_file, mission));
    const double load_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_load)
            .count();
    StereoRenderer renderer(scene, config);
    std::vector<double> ms, wall_ms;
    const std::vector<View> mission_views = views(mission);
    for (int r = 0; r < repeats; ++r)
      for (const View& v : mission_views)
      {
        const auto t0 = std::chrono::steady_clock::now();
        const double cpu0 = threadCpuMs();
        const StereoRenderer::Frame frame = renderer.render(leftCamera(v));
        ms.push_back(threadCpuMs() - cpu0);
        wall_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        if (r == 0 && !png_dir.empty() && (&v == &mission_views[0] || &v == &mission_views[1]))
        {
          const std::string stem =
              png_dir + "/" + mission + "_" + std::to_string(&v - &mission_views[0]);
          cv::imwrite(stem + "_left.png", frame.left);
          cv::imwrite(stem + "_right.png", frame.right);
          cv::Mat depth_view;
          cv::Mat(frame.depth_left_m).convertTo(depth_view, CV_8U, 255.0 / 20.0);
          cv::imwrite(stem + "_depth.png", depth_view);
        }
      }
    all_ms.insert(all_ms.end(), ms.begin(), ms.end());
    std::printf(
        "  %-8s %zu faces (loaded in %.0f ms): pair %6.2f ms median, %6.2f ms p90 of CPU "
        "time over %zu renders (wall: %.2f ms median)\n",
        mission.c_str(), scene->faces().size(), load_ms, median(ms), percentile90(ms), ms.size(),
        median(wall_ms));
  }

  // Motion blur multiplies the cost by its sub-frame count.
  auto scene = std::make_shared<const Scene>(loadScene(scene_file, "cylinder"));
  config.motion_blur_samples = 3;
  StereoRenderer blurred(scene, config);
  std::vector<double> blur_ms;
  const View v0 = views("cylinder")[5];
  View v1 = v0;
  v1.yaw += 0.01;
  for (int r = 0; r < 5 * repeats; ++r)
  {
    const double cpu0 = threadCpuMs();
    blurred.render(leftCamera(v1), leftCamera(v0));
    blur_ms.push_back(threadCpuMs() - cpu0);
  }
  std::printf("  all      pair %6.2f ms median, %6.2f ms p90 of CPU time (budget 25 ms)\n",
              median(all_ms), percentile90(all_ms));
  std::printf("  motion blur with 3 sub-frames: pair %6.2f ms median\n", median(blur_ms));
  return 0;
}
