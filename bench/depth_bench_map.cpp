// The depth benchmark's map section, see depth_bench_map.h.
#include "depth_bench_map.h"

#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/mapping_evaluation.h"
#include "surface_teleop/mapping/tsdf_map.h"
#include "surface_teleop/sim/scene.h"
#include "surface_teleop/sim/stereo_renderer.h"

#include <cstdio>
#include <memory>

namespace depth_bench
{
namespace
{
using namespace surface_teleop;

// The tunnel mission's side view of the wagon (the bench's "warehouse wagon side" frame at
// x = 0), flown along the wagon at 1.8 m.
constexpr double kPassStartX_m = -2.0;
constexpr double kPassEndX_m = 2.0;
constexpr int kPassFrames = 21;
constexpr double kPassY_m = -3.4;
constexpr double kPassZ_m = 1.8;
// The stereo_depth node's search range and the mapper's depth range.
constexpr int kNodeDispMaxPx = 95;
constexpr double kMaxDepth_m = 6.0;

}  // namespace

void printWagonMapCompleteness(
    const std::string& source_dir,
    const std::vector<std::pair<std::string, vision::ElasConfig>>& configs)
{
  auto scene = std::make_shared<const sim::Scene>(
      sim::loadScene(source_dir + "/config/scenes/warehouse.yaml", "tunnel"));
  sim::StereoRenderer::Config camera;  // the camera block of config/m100_sim.yaml
  camera.gain_jitter = 0.02;
  camera.right_gain_ratio = 0.97;
  camera.noise_stddev_gray = 1.5;
  camera.optical_blur_sigma_px = 0.5;
  sim::StereoRenderer renderer(scene, camera);
  const sim::StereoRenderer::Intrinsics k = renderer.intrinsics();
  std::vector<sim::StereoRenderer::Frame> pairs;
  std::vector<mapping::MappingFrame> frames(kPassFrames);
  for (int i = 0; i < kPassFrames; ++i)
  {
    Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
    T_M_B.translation() = Eigen::Vector3d(
        kPassStartX_m + (kPassEndX_m - kPassStartX_m) * i / (kPassFrames - 1), kPassY_m, kPassZ_m);
    T_M_B.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    frames[i].T_M_C = T_M_B * sim::StereoRig().leftInBase();
    pairs.push_back(renderer.render(frames[i].T_M_C));
    const cv::Mat& z = pairs.back().depth_left_m;
    frames[i].true_depth_m.assign(z.ptr<float>(), z.ptr<float>() + z.total());
  }
  std::printf(
      "\nMap of the wagon's side (tunnel mission): %d frames along it at 1.8 m, x from %.0f to "
      "%.0f m, %d disparities (the node's), the mapper's TSDF (5 cm voxels, depth <= %.0f m); "
      "coverage: share of the wagon's true surface seen by the camera with a mesh vertex within "
      "5 cm\n",
      kPassFrames, kPassStartX_m, kPassEndX_m, kNodeDispMaxPx + 1, kMaxDepth_m);
  std::printf("%-36s %9s %9s %9s %9s\n", "depth", "coverage", "samples", "rms_cm", "<=5cm%");
  for (const auto& [name, preset_config] : configs)
  {
    vision::ElasConfig config = preset_config;
    config.disp_max_px = kNodeDispMaxPx;
    vision::ElasMatcher matcher(config);
    mapping::TsdfMap::Config map_config;
    map_config.max_depth_m = kMaxDepth_m;
    mapping::TsdfMap map(map_config);
    mapping::BlockMesher mesher{mapping::BlockMesher::Config()};
    cv::Mat disparity;
    for (int i = 0; i < kPassFrames; ++i)
    {
      matcher.match(pairs[i].left, pairs[i].right, &disparity);
      frames[i].depth = mapping::depthFromDisparity(
          disparity.ptr<float>(), disparity.cols, disparity.rows,
          static_cast<int>(disparity.step1()), k.fx_px, k.fy_px, k.cx_px, k.cy_px,
          camera.baseline_m, map_config.min_depth_m, kMaxDepth_m);
      map.integrate(frames[i].depth, frames[i].T_M_C);
    }
    mesher.update(&map);
    const mapping::MeshAccuracy a =
        mapping::evaluateMesh(mesher, *scene, frames, "wagon", kMaxDepth_m);
    std::printf("%-36s %8.1f%% %9zu %9.1f %8.1f%%\n", name.c_str(), 100 * a.coverage,
                a.seen_samples, 100 * a.rms_m, 100 * a.within_5cm);
    std::fflush(stdout);
  }
}

}  // namespace depth_bench
