// The warehouse scene: the missions' structures stand where their virtual surfaces expect them
// and leave the surfaces free to fly; textures have the configured contrast; a malformed
// scene file is refused with a message naming the entry.
#include "surface_teleop/sim/scene.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace sim
{
namespace
{
const std::string kSourceDir = SURFACE_TELEOP_SOURCE_DIR;
const std::string kWarehouse = kSourceDir + "/config/scenes/warehouse.yaml";

Eigen::Vector3d vec(const YAML::Node& node)
{
  return Eigen::Vector3d(node[0].as<double>(), node[1].as<double>(), node[2].as<double>());
}

YAML::Node surface(const std::string& name)
{
  return YAML::LoadFile(kSourceDir + "/config/surfaces/" + name + ".yaml")["surface"];
}

// Samples of the tunnel surface (the three planes over the wagon), map frame.
std::vector<Eigen::Vector3d> tunnelSamples(const YAML::Node& s)
{
  const Eigen::Vector3d p = vec(s["point"]);
  const double length = s["length"].as<double>(), wb = s["width_bottom"].as<double>(),
               wt = s["width_top"].as<double>(), h = s["height"].as<double>();
  std::vector<Eigen::Vector3d> samples;
  for (double x = -0.5 * length; x <= 0.5 * length + 1e-9; x += 0.5)
    for (double k = 0.0; k <= 1.0 + 1e-9; k += 0.05)
    {
      for (double side : {-1.0, 1.0})  // slanted sides, bottom edge to top edge
        samples.push_back(p + Eigen::Vector3d(x, side * (0.5 * wb + k * 0.5 * (wt - wb)), k * h));
      samples.push_back(p + Eigen::Vector3d(x, (k - 0.5) * wt, h));  // top
    }
  return samples;
}
}  // namespace

TEST(SceneTest, DistanceToAFaceIsToItsPlaneInsideAndToItsBorderOutside)
{
  // Given a 2 m x 1 m rectangle in the z = 0 plane, centred at the origin
  Scene scene;
  RectangleSpec r;
  r.name = "slab";
  r.size_u_m = 2.0;
  r.size_v_m = 1.0;
  scene.addRectangle(r);
  // Then a point above it is at its height, one beside it at the distance to the nearest edge
  // or corner, on either side
  EXPECT_NEAR(scene.distance(Eigen::Vector3d(0.3, -0.2, 0.7)), 0.7, 1e-12);
  EXPECT_NEAR(scene.distance(Eigen::Vector3d(0.3, -0.2, -0.4)), 0.4, 1e-12);
  EXPECT_NEAR(scene.distance(Eigen::Vector3d(1.5, 0.0, 0.0)), 0.5, 1e-12);
  EXPECT_NEAR(scene.distance(Eigen::Vector3d(1.3, 0.9, 0.0)), std::hypot(0.3, 0.4), 1e-12);
  EXPECT_NEAR(scene.distance(Eigen::Vector3d(0.0, 0.8, 0.4)), std::hypot(0.3, 0.4), 1e-12);
  // And a prefix that names no object finds no surface
  EXPECT_TRUE(std::isinf(scene.distance(Eigen::Vector3d::Zero(), "pillar")));
}

TEST(SceneTest, ClearanceIsNegativeInsideASolidAndSkipsWhatLiesOnTheFloor)
{
  // Given a 2 m cube on a floor slab with a marking painted on it, and a rectangle (no inside)
  Scene scene;
  BoxSpec box;
  box.name = "crate";
  box.center_m = Eigen::Vector3d(0.0, 0.0, 1.0);
  box.size_m = Eigen::Vector3d(2.0, 2.0, 2.0);
  scene.addBox(box);
  BoxSpec floor;
  floor.name = "floor";
  floor.center_m = Eigen::Vector3d(0.0, 0.0, -0.1);
  floor.size_m = Eigen::Vector3d(20.0, 20.0, 0.2);
  scene.addBox(floor);
  RectangleSpec sign;
  sign.name = "sign";
  sign.center_m = Eigen::Vector3d(5.0, 0.0, 1.0);
  sign.axis_u = Eigen::Vector3d::UnitY();
  sign.axis_v = Eigen::Vector3d::UnitZ();
  scene.addRectangle(sign);
  RectangleSpec marking;
  marking.name = "marking";
  marking.center_m = Eigen::Vector3d(-5.0, 0.0, 0.003);
  scene.addRectangle(marking);
  constexpr double kAboveTheFloor = 0.02;
  std::string object;
  // Then outside the cube the clearance is the distance to it, inside it is negative
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(1.5, 0.0, 1.0), kAboveTheFloor, &object), 0.5, 1e-12);
  EXPECT_EQ(object, "crate");
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(0.8, 0.1, 1.2), kAboveTheFloor, &object), -0.2,
              1e-12);
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(1.3, 1.4, 1.0), kAboveTheFloor), std::hypot(0.3, 0.4),
              1e-12);
  // the floor and its marking count only below the height (a MAV standing on them is not in
  // contact with a structure), and a rectangle is passed on either side at a distance
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(-5.0, 0.0, 0.15), -1.0, &object), 0.147, 1e-12);
  EXPECT_EQ(object, "marking");
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(-5.0, 0.0, 0.15), kAboveTheFloor), 4.0, 1e-12);
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(5.2, 0.0, 1.0), kAboveTheFloor, &object), 0.2, 1e-12);
  EXPECT_EQ(object, "sign");
  EXPECT_NEAR(scene.clearance(Eigen::Vector3d(4.7, 0.0, 1.0), kAboveTheFloor), 0.3, 1e-12);
}

TEST(SceneTest, PillarStandsAtTheCylinderMissionOrigin)
{
  const Scene scene = loadScene(kWarehouse, "cylinder");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const Face& face : scene.faces())
    if (scene.objectNames()[face.object] == "pillar")
      for (const Eigen::Vector3d& c : face.corners_m)
      {
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
  // Square section about 1 m wide, centred on the cylinder's axis, 7-8 m tall from the floor.
  EXPECT_NEAR(0.5 * (lo.x() + hi.x()), 0.0, 1e-6);
  EXPECT_NEAR(0.5 * (lo.y() + hi.y()), 0.0, 1e-6);
  EXPECT_NEAR(hi.x() - lo.x(), 1.0, 0.2);
  EXPECT_NEAR(hi.y() - lo.y(), 1.0, 0.2);
  EXPECT_NEAR(lo.z(), 0.0, 1e-6);
  EXPECT_GE(hi.z(), 7.0);
  EXPECT_LE(hi.z(), 8.0);
}

TEST(SceneTest, CylinderSurfaceIsFreeAndFacesThePillar)
{
  const YAML::Node s = surface("cylinder");
  const Scene scene = loadScene(kWarehouse, "cylinder");
  const Eigen::Vector3d axis = vec(s["point"]);
  const double r = s["radius"].as<double>(), h = s["height"].as<double>();
  for (double a = 0.0; a < 2.0 * M_PI; a += 0.1)
    for (double z = 0.0; z <= h; z += 0.5)
    {
      const Eigen::Vector3d p = axis + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
      // The floor is 1 m under the surface's bottom edge; nothing else is closer.
      ASSERT_GT(scene.distance(p), 0.99) << "obstacle near the cylinder at " << p.transpose();
      // The pillar, 0.5 m from the axis, is what the camera looks at from the surface.
      EXPECT_NEAR(scene.distance(p, "pillar"), r - 0.5, 0.3);
    }
}

TEST(SceneTest, PlaneSurfaceIsFreeAndTheStructureIsAboutFourMetresBehindIt)
{
  const YAML::Node s = surface("plane");
  const Scene scene = loadScene(kWarehouse, "plane");
  const Eigen::Vector3d c = vec(s["point"]), u1 = vec(s["u1"]), u2 = vec(s["u2"]);
  const double w1 = s["width1"].as<double>(), w2 = s["width2"].as<double>();
  const Eigen::Vector3d towards_structure = -u1.cross(u2);  // u1 x u2 points at the MAV
  for (double a = -0.5; a <= 0.5; a += 0.05)
    for (double b = -0.5; b <= 0.5; b += 0.1)
    {
      const Eigen::Vector3d p = c + a * w1 * u1 + b * w2 * u2;
      ASSERT_GT(scene.distance(p), 0.99) << "obstacle near the plane at " << p.transpose();
    }
  // The mezzanine's front: 4 m away along the plane's inward normal from its centre line.
  const double front = scene.distance(c + 4.0 * towards_structure, "mezzanine");
  EXPECT_LT(front, 0.6);
}

TEST(SceneTest, WagonSitsInsideTheTunnelCloseToItsPlanes)
{
  const YAML::Node s = surface("tunnel");
  const Scene scene = loadScene(kWarehouse, "tunnel");
  const double bottom_z = vec(s["point"]).z();
  double closest = std::numeric_limits<double>::infinity();
  double farthest_of_closest = 0.0;
  for (const Eigen::Vector3d& p : tunnelSamples(s))
  {
    ASSERT_GT(scene.distance(p), 0.45) << "obstacle on the tunnel at " << p.transpose();
    const double to_wagon = scene.distance(p, "wagon");
    closest = std::min(closest, to_wagon);
    // Above the lowest band of the slanted sides (which looks at the bogies), the wagon's
    // body is within about a metre everywhere, its ends included.
    if (p.z() >= bottom_z + 0.75)
      farthest_of_closest = std::max(farthest_of_closest, to_wagon);
  }
  EXPECT_GT(closest, 0.45);
  EXPECT_LT(farthest_of_closest, 1.1);
}

TEST(SceneTest, OriginsMoveTheWholeWarehouse)
{
  const Scene at_cylinder = loadScene(kWarehouse, "cylinder");
  const Scene at_plane = loadScene(kWarehouse, "plane");
  ASSERT_EQ(at_cylinder.faces().size(), at_plane.faces().size());
  // The pillar at W(-16, -8) seen from the plane mission's origin W(12, 6).
  const Eigen::Vector3d pillar_in_plane_map(-28.0, -14.0, 3.0);
  EXPECT_LT(at_plane.distance(pillar_in_plane_map, "pillar"), 0.51);
}

TEST(SceneTest, RepeatExpandsNamedCopies)
{
  const Scene scene = parseScene(R"(
textures: {wood: {type: wood}}
objects:
  - {name: crate, type: box, center: [0, 0, 0.5], size: [1, 1, 1], texture: wood,
     repeat: {count: 3, step: [2, 0, 0]}}
)",
                                 "");
  ASSERT_EQ(scene.objectNames().size(), 3u);
  EXPECT_EQ(scene.objectNames()[2], "crate[2]");
  EXPECT_EQ(scene.faces().size(), 18u);
  EXPECT_NEAR(scene.distance(Eigen::Vector3d(4.0, 0.0, 0.5), "crate[2]"), 0.5, 1e-9);
}

TEST(TextureTest, AlbedoHasTheConfiguredContrast)
{
  for (TextureType type : {TextureType::kConcrete, TextureType::kBrick, TextureType::kWood,
                           TextureType::kPaintedMetal, TextureType::kFlat})
    for (double contrast : {0.02, 0.1, 0.25})
    {
      TextureSpec spec;
      spec.type = type;
      spec.mean_albedo = 0.5;
      spec.contrast = contrast;
      const Texture texture(spec);
      double sum = 0.0, sum_sq = 0.0;
      for (std::uint8_t v : texture.baseLevel())
      {
        sum += v;
        sum_sq += static_cast<double>(v) * v;
      }
      const double n = static_cast<double>(texture.baseLevel().size());
      const double mean = sum / n, stddev = std::sqrt(sum_sq / n - mean * mean);
      EXPECT_NEAR(mean, 127.5, 3.0) << toString(type);
      // Quantisation to 8 bits adds about 0.3 gray levels of spread.
      EXPECT_NEAR(stddev / mean, contrast, 0.1 * contrast + 0.004) << toString(type);
    }
}

TEST(TextureTest, MipmapsKeepTheMeanAndSmoothTheDetail)
{
  TextureSpec spec;
  spec.contrast = 0.3;
  const Texture texture(spec);
  ASSERT_EQ(texture.levels(), 10);  // 512 down to 1
  const float far = texture.sample(0.3f, 0.7f, texture.levels() - 1);
  EXPECT_NEAR(far, 0.5, 0.03);
  // Wrapping: one tile further gives the same texel.
  EXPECT_NEAR(texture.sample(0.3f, 0.7f, 0), texture.sample(0.3f + 2.0f, 0.7f - 2.0f, 0), 1e-4);
}

// A malformed scene is refused with a message naming the file, the entry and the problem.
void expectSceneError(const std::string& yaml, const std::vector<std::string>& fragments)
{
  try
  {
    parseScene(yaml, "", "bad.yaml");
    ADD_FAILURE() << "accepted:\n" << yaml;
  }
  catch (const SceneError& e)
  {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.yaml", 0), 0u) << what;
    for (const std::string& fragment : fragments)
      EXPECT_NE(what.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << what;
  }
}

TEST(SceneErrorTest, NamesTheBadEntry)
{
  const std::string header =
      "textures: {c: {type: concrete}}\nobjects:\n"
      "  - {name: ok, type: box, center: [0, 0, 0], size: [1, 1, 1], "
      "texture: c}\n";
  expectSceneError(header +
                       "  - {name: flat_box, type: box, center: [0, 0, 0], size: [1, 1], "
                       "texture: c}\n",
                   {"objects[1] (flat_box)", "size"});
  expectSceneError(header +
                       "  - {name: neg, type: box, center: [0, 0, 0], size: [1, -1, 1], "
                       "texture: c}\n",
                   {"objects[1] (neg)", "size must have 3 positive numbers"});
  expectSceneError(header +
                       "  - {name: typo, type: box, centre: [0, 0, 0], size: [1, 1, 1], "
                       "texture: c}\n",
                   {"objects[1] (typo)", "unknown key 'centre'"});
  expectSceneError(header +
                       "  - {name: ghost, type: box, center: [0, 0, 0], size: [1, 1, 1], "
                       "texture: marble}\n",
                   {"objects[1] (ghost)", "texture 'marble' is not defined"});
  expectSceneError(header + "  - {name: sphere, type: sphere, center: [0, 0, 0], texture: c}\n",
                   {"objects[1] (sphere)", "unknown type 'sphere'"});
  expectSceneError(header +
                       "  - {name: skew, type: rectangle, center: [0, 0, 0], axis_u: [1, 0, "
                       "0], axis_v: [1, 1, 0], size: [1, 1], texture: c}\n",
                   {"objects[1] (skew)", "orthogonal"});
  expectSceneError("textures: {shiny: {type: chrome}}\nobjects: []\n",
                   {"textures/shiny", "unknown texture type 'chrome'"});
  expectSceneError("textures: {c: {type: concrete, contrast: -1}}\nobjects: []\n",
                   {"textures/c", "contrast"});
  expectSceneError("objects: [}\n", {"not valid YAML"});
  expectSceneError("textures: {}\n", {"objects must be a non-empty list"});
}

TEST(SceneErrorTest, UnknownOriginListsTheKnownOnes)
{
  try
  {
    loadScene(kWarehouse, "bridge");
    FAIL() << "accepted an unknown origin";
  }
  catch (const SceneError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("origin 'bridge'"), std::string::npos) << what;
    EXPECT_NE(what.find("cylinder, plane, tunnel"), std::string::npos) << what;
  }
  EXPECT_THROW(loadScene("/nonexistent/scene.yaml", ""), SceneError);
}

}  // namespace sim
}  // namespace surface_teleop
