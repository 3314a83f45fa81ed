// The mapper on what the node really gets: the simulated warehouse's stereo pairs along the
// cylinder mission's orbit, matched by the stereo_depth node's matcher. The mesh must lie on the
// scene's true geometry and cover the pillar the camera saw (the benchmark runs the long
// sequence and prints the figures; this is a shorter arc with regression thresholds).
#include "surface_teleop/mapping/mapping_evaluation.h"

#include <gtest/gtest.h>

namespace surface_teleop
{
namespace mapping
{
namespace
{
TEST(MappingWarehouseTest, MeshOfAnOrbitArcIsOnTheSceneAndCoversThePillar)
{
  // Given 16 depth frames over 30 deg of the orbit, integrated at 5 cm
  OrbitSpec orbit;
  orbit.arc_deg = 30.0;
  orbit.frames = 16;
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
  RecordProperty("rms_mm", static_cast<int>(1000 * a.rms_m));
  RecordProperty("coverage_permille", static_cast<int>(1000 * a.coverage));
  ASSERT_GT(a.vertices, 20000u);
  ASSERT_GT(a.seen_samples, 10000u);
  EXPECT_LT(a.rms_m, 0.03);
  EXPECT_GT(a.within_5cm, 0.9);
  EXPECT_GT(a.coverage, 0.85);
  // And the memory is what the blocks hold: 8 bytes a voxel plus little overhead
  const double per_voxel =
      static_cast<double>(map.memoryBytes()) / (map.blockCount() * TsdfMap::kBlockVoxels);
  EXPECT_LT(per_voxel, 9.0);
}
}  // namespace
}  // namespace mapping
}  // namespace surface_teleop
