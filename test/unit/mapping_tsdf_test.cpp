// The TSDF map on analytic depth: the mesh lies on the true surface, the stereo noise averages
// out, a frame re-meshes only the blocks it touched, bad input is refused or skipped, and the
// exported PLY and OctoMap read back with the surface where it is.
#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/map_export.h"
#include "surface_teleop/mapping/tsdf_map.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>

namespace surface_teleop
{
namespace mapping
{
namespace
{
// The on-board camera: 640x480, 100 deg horizontal field of view.
DepthImage emptyImage()
{
  DepthImage d;
  d.width_px = 640;
  d.height_px = 480;
  d.fx_px = d.fy_px = 0.5 * 640 / std::tan(0.5 * 100.0 * M_PI / 180.0);
  d.cx_px = 319.5;
  d.cy_px = 239.5;
  d.depth_m.assign(640 * 480, 0.0f);
  return d;
}

// Depth of the plane n . p_C = offset (camera frame) along each pixel's ray, with Gaussian
// noise; pixels whose ray misses it or lands beyond max_m have none.
DepthImage planeDepth(const Eigen::Vector3d& n, double offset, double noise_m, std::mt19937* rng,
                      double max_m = 10.0)
{
  DepthImage d = emptyImage();
  std::normal_distribution<float> noise(0.0f, static_cast<float>(noise_m));
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
    {
      const Eigen::Vector3d ray((u - d.cx_px) / d.fx_px, (v - d.cy_px) / d.fy_px, 1.0);
      const double z = offset / n.dot(ray);
      if (z > 0.0 && z < max_m)
        d.depth_m[v * d.width_px + u] = static_cast<float>(z) + (noise_m > 0 ? noise(*rng) : 0.0f);
    }
  return d;
}

// The camera 2 m above a floor (z = 0 in the map frame), looking 40 deg down from the horizon.
Eigen::Isometry3d cameraOverFloor(double x_m = 0.0)
{
  Eigen::Isometry3d T_M_C = Eigen::Isometry3d::Identity();
  // Optical axes in the map: z forward (+x tilted down), x right (-y), y down.
  const double tilt = 40.0 * M_PI / 180.0;
  const Eigen::Vector3d forward(std::cos(tilt), 0.0, -std::sin(tilt));
  const Eigen::Vector3d right(0.0, -1.0, 0.0);
  T_M_C.linear().col(0) = right;
  T_M_C.linear().col(1) = forward.cross(right);
  T_M_C.linear().col(2) = forward;
  T_M_C.translation() = Eigen::Vector3d(x_m, 0.0, 2.0);
  return T_M_C;
}

DepthImage floorDepth(const Eigen::Isometry3d& T_M_C, double noise_m, std::mt19937* rng)
{
  // The floor's normal and offset in the camera frame: n_C . p_C = -n_M . t (the camera at
  // height h sees the plane at distance h along -n).
  const Eigen::Vector3d n_C = T_M_C.linear().transpose() * Eigen::Vector3d::UnitZ();
  return planeDepth(-n_C, T_M_C.translation().z(), noise_m, rng, 6.0);
}

struct Accuracy
{
  std::size_t vertices = 0;
  double rms_m = 0.0;
  double max_m = 0.0;
};

Accuracy floorAccuracy(const BlockMesher& mesher)
{
  Accuracy a;
  double sum = 0.0;
  for (const auto& entry : mesher.meshes())
    for (const Eigen::Vector3f& p : entry.second.triangles_m)
    {
      sum += p.z() * p.z();
      a.max_m = std::max(a.max_m, static_cast<double>(std::abs(p.z())));
      ++a.vertices;
    }
  a.rms_m = a.vertices ? std::sqrt(sum / a.vertices) : 0.0;
  return a;
}

TEST(TsdfMapTest, MeshOfANoiselessFloorLiesOnIt)
{
  // Given a map at 5 cm and three noiseless views of the floor
  TsdfMap map(TsdfMap::Config{});
  BlockMesher mesher(BlockMesher::Config{});
  std::mt19937 rng(1);
  for (double x : {0.0, 0.1, 0.2})
    map.integrate(floorDepth(cameraOverFloor(x), 0.0, &rng), cameraOverFloor(x));
  // When meshed
  mesher.update(&map);
  // Then every vertex is on the floor within a fraction of a voxel, and the mesh spans the
  // floor seen within 6 m (several square metres of triangles)
  const Accuracy a = floorAccuracy(mesher);
  ASSERT_GT(a.vertices, 10000u);
  EXPECT_LT(a.max_m, 0.01);
  double area = 0.0;
  for (const auto& entry : mesher.meshes())
    for (std::size_t i = 0; i + 2 < entry.second.triangles_m.size(); i += 3)
    {
      const auto& t = entry.second.triangles_m;
      area += 0.5 * (t[i + 1] - t[i]).cross(t[i + 2] - t[i]).norm();
    }
  EXPECT_GT(area, 15.0);
}

TEST(TsdfMapTest, StereoLikeNoiseAveragesOut)
{
  // Given 20 views of the floor with 3 cm of depth noise per pixel
  TsdfMap map(TsdfMap::Config{});
  BlockMesher mesher(BlockMesher::Config{});
  std::mt19937 rng(2);
  for (int i = 0; i < 20; ++i)
  {
    const Eigen::Isometry3d T_M_C = cameraOverFloor(0.02 * i);
    map.integrate(floorDepth(T_M_C, 0.03, &rng), T_M_C);
  }
  mesher.update(&map);
  // Then the mesh is within 1 cm RMS of the floor: the weighted mean beats one frame's noise
  const Accuracy a = floorAccuracy(mesher);
  ASSERT_GT(a.vertices, 10000u);
  EXPECT_LT(a.rms_m, 0.01);
}

TEST(TsdfMapTest, OnlyTheBlocksAFrameTouchedAreMeshedAgain)
{
  TsdfMap map(TsdfMap::Config{});
  BlockMesher mesher(BlockMesher::Config{});
  std::mt19937 rng(3);
  const Eigen::Isometry3d T_M_C = cameraOverFloor();
  for (int i = 0; i < 3; ++i)
    map.integrate(floorDepth(T_M_C, 0.0, &rng), T_M_C);
  const std::size_t first = mesher.update(&map).size();
  ASSERT_GT(first, 50u);
  // When nothing was integrated since, nothing changes
  EXPECT_TRUE(mesher.update(&map).empty());
  // When a frame sees only a 40 x 40 pixel patch of the floor
  DepthImage patch = floorDepth(T_M_C, 0.01, &rng);
  for (int v = 0; v < patch.height_px; ++v)
    for (int u = 0; u < patch.width_px; ++u)
      if (std::abs(u - 320) > 20 || std::abs(v - 300) > 20)
        patch.depth_m[v * patch.width_px + u] = 0.0f;
  map.integrate(patch, T_M_C);
  const std::vector<GridIndex> changed = mesher.update(&map);
  // Then a handful of blocks are meshed again, each one that changed being one the patch's
  // band reached or a neighbour below it
  EXPECT_GT(changed.size(), 0u);
  EXPECT_LT(changed.size(), first / 5);
}

TEST(TsdfMapTest, BadDepthIsSkippedAndMalformedImagesRefused)
{
  TsdfMap map(TsdfMap::Config{});
  DepthImage d = emptyImage();
  d.depth_m.assign(d.depth_m.size(), std::numeric_limits<float>::quiet_NaN());
  for (int i = 0; i < 1000; ++i)
  {
    d.depth_m[i] = std::numeric_limits<float>::infinity();
    d.depth_m[i + 1000] = -1.0f;
    d.depth_m[i + 2000] = 200.0f;  // beyond max_depth_m
  }
  const TsdfMap::IntegrationStats stats = map.integrate(d, Eigen::Isometry3d::Identity());
  EXPECT_EQ(stats.pixels_with_depth, 0u);
  EXPECT_EQ(map.blockCount(), 0u);

  DepthImage short_image = emptyImage();
  short_image.depth_m.resize(100);
  EXPECT_THROW(map.integrate(short_image, Eigen::Isometry3d::Identity()), std::invalid_argument);
  DepthImage no_intrinsics = emptyImage();
  no_intrinsics.fx_px = 0.0;
  EXPECT_THROW(map.integrate(no_intrinsics, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

TEST(TsdfMapTest, DepthEdgesAreNotIntegrated)
{
  // Given a wall at 2 m in the left half of the image and one at 4 m in the right half
  DepthImage d = emptyImage();
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
      d.depth_m[v * d.width_px + u] = u < 320 ? 2.0f : 4.0f;
  TsdfMap::Config keep_all;
  keep_all.max_depth_step_ratio = 0.0;
  TsdfMap unfiltered(keep_all);
  TsdfMap filtered(TsdfMap::Config{});
  const std::size_t n = d.depth_m.size();
  // Then the columns within depth_edge_radius_px of the step are dropped, and only they
  const std::size_t band = 2 * TsdfMap::Config().depth_edge_radius_px;
  EXPECT_EQ(unfiltered.integrate(d, Eigen::Isometry3d::Identity()).pixels_with_depth, n);
  EXPECT_EQ(filtered.integrate(d, Eigen::Isometry3d::Identity()).pixels_with_depth,
            n - band * static_cast<std::size_t>(d.height_px));
}

TEST(TsdfMapTest, PointsBelowTheFloorAreNotIntegrated)
{
  // Given the camera 2 m above the floor seeing, in its lower half, false matches that put the
  // floor 1.5 m below where it is (as a landed camera's too-near floor comes out)
  const Eigen::Isometry3d T_M_C = cameraOverFloor();
  std::mt19937 rng(3);
  DepthImage d = floorDepth(T_M_C, 0.0, &rng);
  Eigen::Isometry3d T_below = T_M_C;
  T_below.translation().z() = 3.5;  // the same rays hit a floor 1.5 m lower
  const DepthImage ghost = floorDepth(T_below, 0.0, &rng);
  std::size_t ghost_pixels = 0;
  for (int v = d.height_px / 2; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u)
    {
      const std::size_t i = static_cast<std::size_t>(v * d.width_px + u);
      d.depth_m[i] = ghost.depth_m[i];
      ghost_pixels += ghost.depth_m[i] > 0.0f;
    }
  ASSERT_GT(ghost_pixels, 10000u);
  TsdfMap::Config keep_all;
  keep_all.max_depth_step_ratio = 0.0;  // the step between the halves is an edge: keep it
  TsdfMap::Config floor_bound = keep_all;
  floor_bound.min_point_z_m = -0.25;
  TsdfMap unbounded(keep_all), bounded(floor_bound);
  const std::size_t with_depth = unbounded.integrate(d, T_M_C).pixels_with_depth;
  // Then exactly the ghost's pixels are dropped, and no block below the floor is allocated
  EXPECT_EQ(bounded.integrate(d, T_M_C).pixels_with_depth, with_depth - ghost_pixels);
  auto lowest = [](const TsdfMap& map)
  {
    int z = 1 << 20;
    for (const auto& block : map.blocks())
      z = std::min(z, block.index.z());
    return z;
  };
  EXPECT_LT(lowest(unbounded), -3);  // 40 cm blocks: the ghost reached them
  EXPECT_GE(lowest(bounded), -1);    // only the truncation band of the floor below z = 0
}

TEST(TsdfMapTest, InvalidConfigNamesTheField)
{
  TsdfMap::Config c;
  c.voxel_size_m = 0.0;
  EXPECT_NE(validate(c).find("voxel_size_m"), std::string::npos);
  c = TsdfMap::Config();
  c.truncation_m = 0.01;
  EXPECT_NE(validate(c).find("truncation_m"), std::string::npos);
  c = TsdfMap::Config();
  c.max_depth_m = 0.1;
  EXPECT_NE(validate(c).find("max_depth_m"), std::string::npos);
  c = TsdfMap::Config();
  c.max_depth_step_ratio = -0.1;
  EXPECT_NE(validate(c).find("max_depth_step_ratio"), std::string::npos);
  c = TsdfMap::Config();
  c.min_point_z_m = std::nan("");
  EXPECT_NE(validate(c).find("min_point_z_m"), std::string::npos);
  c = TsdfMap::Config();
  c.allocation_stride_px = 0;
  EXPECT_NE(validate(c).find("allocation_stride_px"), std::string::npos);
  EXPECT_THROW(TsdfMap{c}, std::invalid_argument);
  BlockMesher::Config m;
  m.min_weight = -1.0f;
  EXPECT_NE(validate(m).find("min_weight"), std::string::npos);
}

TEST(MapExportTest, PlyAndOctomapReadBackWithTheFloorWhereItIs)
{
  TsdfMap map(TsdfMap::Config{});
  BlockMesher mesher(BlockMesher::Config{});
  std::mt19937 rng(4);
  const Eigen::Isometry3d T_M_C = cameraOverFloor();
  for (int i = 0; i < 3; ++i)
    map.integrate(floorDepth(T_M_C, 0.0, &rng), T_M_C);
  mesher.update(&map);

  const std::string dir = ::testing::TempDir();
  const std::string ply = dir + "/mapping_test_" + std::to_string(getpid()) + ".ply";
  const std::string bt = dir + "/mapping_test_" + std::to_string(getpid()) + ".bt";
  ExportStats stats;
  std::string why;
  ASSERT_TRUE(writePly(mesher, ply, &stats, &why)) << why;
  EXPECT_EQ(stats.triangles, mesher.triangleCount());
  ASSERT_TRUE(writeOctomap(map, 2.0f, bt, &stats, &why)) << why;
  EXPECT_GT(stats.occupied_voxels, 1000u);
  EXPECT_GT(stats.free_voxels, 1000u);

  // The PLY's header announces what follows, and the file holds exactly that.
  std::ifstream in(ply, std::ios::binary);
  std::string line;
  std::size_t vertices = 0, faces = 0;
  while (std::getline(in, line) && line != "end_header")
  {
    std::sscanf(line.c_str(), "element vertex %zu", &vertices);
    std::sscanf(line.c_str(), "element face %zu", &faces);
  }
  const std::streampos body = in.tellg();
  in.seekg(0, std::ios::end);
  EXPECT_EQ(static_cast<std::size_t>(in.tellg() - body), vertices * 12 + faces * 13);
  EXPECT_EQ(faces, mesher.triangleCount());
  std::vector<Eigen::Vector3f> read_back;
  ASSERT_TRUE(readPlyVertices(ply, &read_back, &why)) << why;
  EXPECT_EQ(read_back.size(), vertices);

  // The floor 2.4 m ahead is occupied, 25 cm above it (beyond the truncation band, in a block
  // the band reached) free.
  octomap::OcTree tree(bt);
  EXPECT_NEAR(tree.getResolution(), 0.05, 1e-9);
  const octomap::OcTreeNode* on_floor = tree.search(2.4, 0.0, 0.0);
  const octomap::OcTreeNode* above = tree.search(2.4, 0.0, 0.25);
  ASSERT_NE(on_floor, nullptr);
  ASSERT_NE(above, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(on_floor));
  EXPECT_FALSE(tree.isNodeOccupied(above));
  std::remove(ply.c_str());
  std::remove(bt.c_str());

  EXPECT_FALSE(writePly(mesher, "/nonexistent_dir/x.ply", &stats, &why));
  EXPECT_NE(why.find("/nonexistent_dir/x.ply"), std::string::npos);
}

}  // namespace
}  // namespace mapping
}  // namespace surface_teleop
