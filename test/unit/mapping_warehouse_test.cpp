// The mapper on what the node really gets: the simulated warehouse's stereo pairs along the
// cylinder mission's orbit, matched by the stereo_depth node's matcher. The mesh must lie on the
// scene's true geometry and cover the pillar the camera saw (the benchmark runs the long
// sequence and prints the figures; this is a shorter arc with regression thresholds).
#include "surface_teleop/mapping/mapping_evaluation.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace surface_teleop
{
namespace mapping
{
namespace
{
TEST(MappingWarehouseTest, MeshOfAnOrbitArcIsOnTheSceneAndCoversThePillar)
{
  // Given 24 depth frames over 60 deg of the orbit, integrated at 5 cm
  OrbitSpec orbit;
  orbit.arc_deg = 60.0;
  orbit.frames = 24;
  std::shared_ptr<const sim::Scene> scene;
  const std::vector<MappingFrame> frames = orbitFrames(SURFACE_TELEOP_SOURCE_DIR, orbit, &scene);
  TsdfMap::Config config;
  config.max_depth_m = orbit.max_depth_m;
  TsdfMap map(config);
  BlockMesher mesher(BlockMesher::Config{});
  for (const MappingFrame& frame : frames)
    map.integrate(frame.depth, frame.T_M_C);
  mesher.update(&map);

  // Then the vertices are on the true surfaces and the pillar seen is in the mesh
  const MeshAccuracy a = evaluateMesh(mesher, *scene, frames, "pillar", orbit.max_depth_m);
  std::printf(
      "vertex RMS %.2f cm, %.1f %% within 5 cm, pillar coverage %.1f %% of %zu samples, "
      "%.2f bytes a voxel\n",
      100 * a.rms_m, 100 * a.within_5cm, 100 * a.coverage, a.seen_samples,
      static_cast<double>(map.memoryBytes()) / (map.blockCount() * TsdfMap::kBlockVoxels));
  ASSERT_GT(a.vertices, 20000u);
  ASSERT_GT(a.seen_samples, 10000u);
  EXPECT_LT(a.rms_m, 0.025);
  EXPECT_GT(a.within_5cm, 0.95);
  EXPECT_GT(a.coverage, 0.9);
  // And the memory is what the blocks hold: 8 bytes a voxel plus little overhead
  const double per_voxel =
      static_cast<double>(map.memoryBytes()) / (map.blockCount() * TsdfMap::kBlockVoxels);
  EXPECT_LT(per_voxel, 9.0);
}
}  // namespace
}  // namespace mapping
}  // namespace surface_teleop
