// The flight report's map figures (tools/map_accuracy): a mesh read back from a PLY, judged
// against the warehouse's true geometry from the views the camera had, and the pillar's true
// section for the detector's error.
#include "surface_teleop/mapping/mapping_evaluation.h"
#include "surface_teleop/mapping/map_export.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace surface_teleop
{
namespace mapping
{
namespace
{
std::shared_ptr<const sim::Scene> warehouse()
{
  return std::make_shared<const sim::Scene>(sim::loadScene(
      std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/scenes/warehouse.yaml", "cylinder"));
}

// The left optical frame 3.5 m in front of the pillar's west face, looking east (+x).
Eigen::Isometry3d facingThePillar()
{
  Eigen::Isometry3d T_M_C = Eigen::Isometry3d::Identity();
  T_M_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_M_C.translation() = Eigen::Vector3d(-4.0, 0.0, 2.0);
  return T_M_C;
}

// Vertices 2 cm apart on the pillar's west face (x = -0.5) and its guard's (x = -0.52),
// moved `offset_m` west.
std::vector<Eigen::Vector3f> westFaces(double offset_m)
{
  std::vector<Eigen::Vector3f> v;
  for (double y = -0.49; y < 0.5; y += 0.02)
    for (double z = 0.01; z < 7.5; z += 0.02)
      v.emplace_back(static_cast<float>((z < 1.2 ? -0.52 : -0.5) - offset_m), static_cast<float>(y),
                     static_cast<float>(z));
  return v;
}

TEST(MappingEvaluationTest, TheWarehousePillarIsTheSquareAtTheOrigin)
{
  VerticalStructure pillar;
  ASSERT_TRUE(verticalStructure(*warehouse(), "pillar", &pillar));
  EXPECT_NEAR(pillar.axis_m.norm(), 0.0, 1e-9);
  EXPECT_NEAR(pillar.radius_m, std::sqrt(0.5), 1e-9);  // 1 m x 1 m: circumscribed
  EXPECT_NEAR(pillar.bottom_m, 0.0, 1e-9);
  EXPECT_NEAR(pillar.top_m, 7.5, 1e-9);
  EXPECT_FALSE(verticalStructure(*warehouse(), "no_such_object", &pillar));
}

TEST(MappingEvaluationTest, AMeshOnTheSeenFaceCoversItAndOneOffBy10cmDoesNot)
{
  // Given what the camera saw from in front of the pillar
  const auto scene = warehouse();
  const std::vector<MappingFrame> views = trueDepthViews(scene, {facingThePillar()});
  ASSERT_EQ(views.size(), 1u);

  // When the mesh lies on the faces it saw, then it is accurate and covers them
  const MeshAccuracy on = evaluateVertices(westFaces(0.0), *scene, views, "pillar", 6.0);
  EXPECT_LT(on.rms_m, 0.005);
  EXPECT_GT(on.within_5cm, 0.99);
  EXPECT_GT(on.seen_samples, 5000u);  // the west faces within the field of view
  EXPECT_GT(on.coverage, 0.95);

  // When it is 10 cm in front of them, then the figures say so
  const MeshAccuracy off = evaluateVertices(westFaces(0.10), *scene, views, "pillar", 6.0);
  EXPECT_NEAR(off.rms_m, 0.10, 0.005);
  EXPECT_LT(off.within_5cm, 0.01);
  EXPECT_EQ(off.seen_samples, on.seen_samples);
  EXPECT_LT(off.coverage, 0.01);
}

TEST(MappingEvaluationTest, PlyVerticesReadBackAndOtherFilesAreRefused)
{
  const std::string path =
      ::testing::TempDir() + "/evaluation_" + std::to_string(getpid()) + ".ply";
  {
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
        << "property float y\nproperty float z\nelement face 0\n"
        << "property list uchar int vertex_indices\nend_header\n";
    const float xyz[6] = {1.0f, 2.0f, 3.0f, -4.0f, 5.5f, 6.25f};
    out.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  std::vector<Eigen::Vector3f> vertices;
  std::string why;
  ASSERT_TRUE(readPlyVertices(path, &vertices, &why)) << why;
  ASSERT_EQ(vertices.size(), 2u);
  EXPECT_EQ(vertices[1], Eigen::Vector3f(-4.0f, 5.5f, 6.25f));

  {  // announces three vertices, holds two
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        << "property float y\nproperty float z\nend_header\n";
    const float xyz[6] = {0, 0, 0, 0, 0, 0};
    out.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  EXPECT_FALSE(readPlyVertices(path, &vertices, &why));
  EXPECT_NE(why.find("ends before"), std::string::npos) << why;
  {
    std::ofstream out(path);
    out << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        << "property float z\nend_header\n0 0 0\n";
  }
  EXPECT_FALSE(readPlyVertices(path, &vertices, &why));
  EXPECT_NE(why.find("not a binary little-endian PLY"), std::string::npos) << why;
  std::remove(path.c_str());
  EXPECT_FALSE(readPlyVertices(path, &vertices, &why));
  EXPECT_NE(why.find(path), std::string::npos);
}
}  // namespace
}  // namespace mapping
}  // namespace surface_teleop
