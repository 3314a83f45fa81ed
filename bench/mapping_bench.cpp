// Mapping benchmark (issue 9): our voxel-hashed TSDF against OctoMap's insertPointCloud and
// Open3D's ScalableTSDFVolume on the same depth frames, at the same voxel size (and, for Open3D,
// the same truncation), each held to one thread, in one run.
//
// Frames: the simulated warehouse along the cylinder mission's orbit (a quarter turn, climbing),
// rendered with the on-board camera's sensor effects and matched by the stereo_depth node's
// matcher: the node's real input. Depth beyond 6 m is dropped for all three.
// Timing: CPU time of the thread per frame (the machine is shared: waiting for a core is not
// the method's), median and max over the frames. Our mesh is updated every 5 frames (1 Hz at
// stereo_depth's 5 Hz) over the blocks changed since the previous update.
// Accuracy against the scene's analytic geometry: RMS distance of the mesh vertices to the
// nearest true surface, share within 5 cm, and the share of the pillar's true surface seen by
// the camera (within 6 m) that has a mesh vertex within 5 cm.
//   bench_mapping [--frames N] [--octomap-frames N] [--max-depth M] [--min-weight W]
//                 [--depth-step R] [--edge-radius PX]  (the map's depth-edge filter)
//                 [--full-weight-depth M]
#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/mapping_evaluation.h"
#include "surface_teleop/mapping/tsdf_map.h"
#include "thread_cpu_time.h"

#include <octomap/OcTree.h>
#include <omp.h>
#include <open3d/Open3D.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

using namespace surface_teleop;
using namespace surface_teleop::mapping;

namespace
{
using surface_teleop::bench::threadCpuMs;

constexpr int kMeshEveryFrames = 5;

struct Summary
{
  double median_ms = 0.0, max_ms = 0.0, mean_ms = 0.0;
};

Summary summarise(std::vector<double> ms)
{
  Summary s;
  if (ms.empty())
    return s;
  std::sort(ms.begin(), ms.end());
  s.median_ms =
      ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
  s.max_ms = ms.back();
  for (double v : ms)
    s.mean_ms += v / ms.size();
  return s;
}

void printRow(const char* name, const Summary& s, int n)
{
  std::printf("  %-44s median %8.2f ms  mean %8.2f ms  max %8.2f ms  (%d frames)\n", name,
              s.median_ms, s.mean_ms, s.max_ms, n);
}

std::vector<Eigen::Vector3d> pointsInMap(const MappingFrame& frame)
{
  std::vector<Eigen::Vector3d> points;
  const DepthImage& d = frame.depth;
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
    {
      const float z = d.depth_m[static_cast<std::size_t>(v) * d.width_px + u];
      if (z > 0.0f)
        points.push_back(frame.T_M_C * Eigen::Vector3d((u - d.cx_px) / d.fx_px * z,
                                                       (v - d.cy_px) / d.fy_px * z, z));
    }
  return points;
}
}  // namespace

int main(int argc, char** argv)
{
  OrbitSpec orbit;
  int octomap_frames = 4;
  BlockMesher::Config mesher_config;
  TsdfMap::Config config;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    if (!std::strcmp(argv[i], "--frames"))
      orbit.frames = std::max(2, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--octomap-frames"))
      octomap_frames = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--max-depth"))
      orbit.max_depth_m = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--min-weight"))
      mesher_config.min_weight = static_cast<float>(std::atof(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--depth-step"))
      config.max_depth_step_ratio = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--full-weight-depth"))
      config.full_weight_depth_m = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--edge-radius"))
      config.depth_edge_radius_px = std::atoi(argv[i + 1]);
  }
  omp_set_num_threads(1);
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);

  std::printf(
      "mapping benchmark: %d depth frames of the warehouse, 640x480, cylinder orbit "
      "r = %.1f m over %.0f deg, depth <= %.0f m; one thread each\n",
      orbit.frames, orbit.radius_m, orbit.arc_deg, orbit.max_depth_m);
  std::shared_ptr<const sim::Scene> scene;
  const double t_render = threadCpuMs();
  const std::vector<MappingFrame> frames = orbitFrames(SURFACE_TELEOP_SOURCE_DIR, orbit, &scene);
  std::size_t depth_pixels = 0;
  for (const MappingFrame& f : frames)
    for (float z : f.depth.depth_m)
      depth_pixels += z > 0.0f;
  std::printf(
      "frames rendered and matched in %.1f s; %.0f pixels with depth per frame on average\n",
      1e-3 * (threadCpuMs() - t_render), static_cast<double>(depth_pixels) / frames.size());

  // --- ours ---
  config.max_depth_m = orbit.max_depth_m;
  TsdfMap map(config);
  BlockMesher mesher(mesher_config);
  std::vector<double> integrate_ms, mesh_ms;
  std::size_t meshed_blocks = 0, voxels_updated = 0, blocks_touched = 0, mesh_vertices_sent = 0;
  for (std::size_t i = 0; i < frames.size(); ++i)
  {
    const double t0 = threadCpuMs();
    const TsdfMap::IntegrationStats stats = map.integrate(frames[i].depth, frames[i].T_M_C);
    integrate_ms.push_back(threadCpuMs() - t0);
    voxels_updated += stats.voxels_updated;
    blocks_touched += stats.blocks_touched;
    if ((i + 1) % kMeshEveryFrames == 0 || i + 1 == frames.size())
    {
      const double t1 = threadCpuMs();
      const std::vector<GridIndex> changed = mesher.update(&map);
      mesh_ms.push_back(threadCpuMs() - t1);
      meshed_blocks += changed.size();
      for (const GridIndex& b : changed)
        if (const BlockMesh* m = mesher.mesh(b))
          mesh_vertices_sent += m->triangles_m.size();
    }
  }

  // --- Open3D ScalableTSDFVolume: same voxel and truncation; its own block size (16^3) and
  // allocation stride (4 px) defaults ---
  open3d::pipelines::integration::ScalableTSDFVolume volume(
      config.voxel_size_m, config.truncation_m,
      open3d::pipelines::integration::TSDFVolumeColorType::NoColor);
  const DepthImage& d0 = frames.front().depth;
  const open3d::camera::PinholeCameraIntrinsic intrinsic(d0.width_px, d0.height_px, d0.fx_px,
                                                         d0.fy_px, d0.cx_px, d0.cy_px);
  std::vector<double> open3d_ms;
  for (const MappingFrame& f : frames)
  {
    open3d::geometry::Image depth, color;
    depth.Prepare(f.depth.width_px, f.depth.height_px, 1, 4);
    std::memcpy(depth.data_.data(), f.depth.depth_m.data(), depth.data_.size());
    color.Prepare(f.depth.width_px, f.depth.height_px, 1, 4);
    const open3d::geometry::RGBDImage rgbd(color, depth);
    const Eigen::Matrix4d extrinsic = f.T_M_C.inverse().matrix();
    const double t0 = threadCpuMs();
    volume.Integrate(rgbd, intrinsic, extrinsic);
    open3d_ms.push_back(threadCpuMs() - t0);
  }
  const double t_o3d_mesh = threadCpuMs();
  const std::shared_ptr<open3d::geometry::TriangleMesh> o3d_mesh = volume.ExtractTriangleMesh();
  const double o3d_mesh_ms = threadCpuMs() - t_o3d_mesh;

  // --- OctoMap insertPointCloud on the first frames (it takes long) ---
  octomap::OcTree tree(config.voxel_size_m);
  std::vector<double> octomap_ms;
  for (int i = 0; i < std::min<int>(octomap_frames, frames.size()); ++i)
  {
    octomap::Pointcloud cloud;
    for (const Eigen::Vector3d& p : pointsInMap(frames[i]))
      cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                      static_cast<float>(p.z()));
    const Eigen::Vector3d o = frames[i].T_M_C.translation();
    const double t0 = threadCpuMs();
    tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()));
    octomap_ms.push_back(threadCpuMs() - t0);
  }

  const Summary ours = summarise(integrate_ms), mesh = summarise(mesh_ms);
  const Summary o3d = summarise(open3d_ms), octo = summarise(octomap_ms);
  std::printf(
      "\nintegration per frame, %.0f cm voxels, truncation %.0f cm (single core, "
      "-march=x86-64-v3):\n",
      100 * config.voxel_size_m, 100 * config.truncation_m);
  printRow("ours (voxel-hashed TSDF, 8^3 blocks)", ours, static_cast<int>(integrate_ms.size()));
  printRow("Open3D ScalableTSDFVolume (0.16, 16^3 units)", o3d, static_cast<int>(open3d_ms.size()));
  printRow("OctoMap OcTree::insertPointCloud", octo, static_cast<int>(octomap_ms.size()));
  std::printf("  ours: %.0f blocks and %.0f voxels updated per frame\n",
              static_cast<double>(blocks_touched) / frames.size(),
              static_cast<double>(voxels_updated) / frames.size());
  std::printf("  speed-up (mean): %.1fx OctoMap (target >= 20x), %.2fx Open3D (target > 1x)\n",
              octo.mean_ms / ours.mean_ms, o3d.mean_ms / ours.mean_ms);
  std::printf("  target ours <= 10 ms per frame: %s (median %.2f ms, max %.2f ms)\n",
              ours.median_ms <= 10.0 ? "met" : "NOT met", ours.median_ms, ours.max_ms);
  std::printf("\nmesh update every %d frames (blocks changed since the last one):\n",
              kMeshEveryFrames);
  printRow("ours (incremental marching cubes)", mesh, static_cast<int>(mesh_ms.size()));
  std::printf("  %.0f block meshes changed per update; target <= 10 ms: %s\n",
              static_cast<double>(meshed_blocks) / mesh_ms.size(),
              mesh.median_ms <= 10.0 ? "met" : "NOT met");
  // What the node sends for these meshes: a geometry_msgs/Point (3 float64) a vertex and about
  // 170 bytes of marker fields a block (the node logs the exact serialized size).
  const double bytes_per_update =
      (24.0 * mesh_vertices_sent + 170.0 * meshed_blocks) / static_cast<double>(mesh_ms.size());
  std::printf("  /map/mesh at 1 Hz (5 Hz depth): about %.0f kB per update, i.e. %.0f kB/s\n",
              bytes_per_update / 1e3, bytes_per_update / 1e3);
  std::printf("  Open3D ExtractTriangleMesh of the whole volume, once: %.1f ms\n", o3d_mesh_ms);

  const MeshAccuracy a = evaluateMesh(mesher, *scene, frames, "pillar", orbit.max_depth_m);
  double o3d_sq = 0.0;
  std::size_t o3d_near = 0;
  for (const Eigen::Vector3d& v : o3d_mesh->vertices_)
  {
    const double dist = scene->distance(v);
    o3d_sq += dist * dist;
    o3d_near += dist <= 0.05;
  }
  const std::size_t o3d_n = o3d_mesh->vertices_.size();
  std::printf("\naccuracy against the scene's true geometry:\n");
  std::printf(
      "  ours:   %zu triangles, vertex RMS %.2f cm (target <= 2.5 cm: %s), %.1f %% within "
      "5 cm\n",
      mesher.triangleCount(), 100 * a.rms_m, a.rms_m <= 0.025 ? "met" : "NOT met",
      100 * a.within_5cm);
  std::printf(
      "          pillar seen (%zu samples, 2 cm apart) with the mesh within 5 cm: %.1f %% "
      "(target >= 90 %%: %s)\n",
      a.seen_samples, 100 * a.coverage, a.coverage >= 0.9 ? "met" : "NOT met");
  std::printf("          by nearest object (largest share of the squared error first):\n");
  for (std::size_t i = 0; i < std::min<std::size_t>(6, a.by_object.size()); ++i)
    std::printf("            %-24s %7zu vertices, RMS %.2f cm\n", a.by_object[i].object.c_str(),
                a.by_object[i].vertices, 100 * a.by_object[i].rms_m);
  std::printf("  Open3D: %zu triangles, vertex RMS %.2f cm, %.1f %% within 5 cm\n",
              o3d_mesh->triangles_.size(), o3d_n ? 100 * std::sqrt(o3d_sq / o3d_n) : 0.0,
              o3d_n ? 100.0 * o3d_near / o3d_n : 0.0);

  const std::size_t voxels = map.blockCount() * TsdfMap::kBlockVoxels;
  std::printf(
      "\nmemory (ours): %zu blocks, %zu voxels, %.2f bytes per allocated voxel, %.1f MB in "
      "total, plus %.1f MB of per-frame buffers\n",
      map.blockCount(), voxels, static_cast<double>(map.memoryBytes()) / voxels,
      map.memoryBytes() / 1e6, map.scratchBytes() / 1e6);
  return 0;
}
