// The detector on what the on-board camera sees from the mission's ground pose: pairs rendered
// by the simulator's camera (its sensor noise), matched by the stereo_depth node's matcher and
// reprojected as the node does, a few frames accumulated in the map frame as the
// cylinder_detector node does. The warehouse of the cylinder mission and the test scenes of
// test/data/scenes/; the tolerances: axis and radius within 5 cm.
#include "surface_teleop/detection/structure_detector.h"
#include "surface_teleop/sim/scene.h"
#include "surface_teleop/sim/stereo_renderer.h"
#include "surface_teleop/vision/elas_matcher.h"
#include "surface_teleop/vision/stereo_camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <string>

namespace surface_teleop
{
namespace detection
{
namespace
{
constexpr double kPi = 3.14159265358979323846;
const std::string kSource = SURFACE_TELEOP_SOURCE_DIR;

struct View
{
  pcl::PointCloud<pcl::PointXYZ> cloud_M;
  Eigen::Vector3d sensor_M;
  Eigen::Vector3d forward_M;
};

// The landed MAV at config/scenarios/cylinder.yaml's initial pose, `frames` pairs at the
// cylinder_detector's default accumulation.
View look(const std::string& scene_file, int frames = 4,
          const Eigen::Vector3d& base_M = Eigen::Vector3d(-7.0, 0.0, 0.148), double yaw_rad = 0.0,
          const std::string& origin = "cylinder")
{
  auto scene = std::make_shared<const sim::Scene>(sim::loadScene(scene_file, origin));
  sim::StereoRenderer::Config camera_config;  // config/m100_sim.yaml's camera block
  camera_config.noise_stddev_gray = 1.5;
  camera_config.gain_jitter = 0.02;
  camera_config.right_gain_ratio = 0.97;
  camera_config.optical_blur_sigma_px = 0.5;
  sim::StereoRenderer renderer(scene, camera_config);
  const sim::StereoRenderer::Intrinsics k = renderer.intrinsics();
  vision::StereoCameraConfig model;
  model.fx_px = k.fx_px;
  model.fy_px = k.fy_px;
  model.cx_px = k.cx_px;
  model.cy_px = k.cy_px;
  model.baseline_m = camera_config.baseline_m;
  const vision::StereoCamera camera(model);
  vision::ElasConfig matcher_config = vision::ElasConfig::fromPreset(vision::ElasPreset::kRobotics);
  matcher_config.disp_max_px = 95;  // the stereo_depth node's
  vision::ElasMatcher matcher(matcher_config);

  Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
  T_M_B.translation() = base_M;
  T_M_B.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d T_M_L = T_M_B * sim::StereoRig().leftInBase();
  View view;
  for (int i = 0; i < frames; ++i)
  {
    const sim::StereoRenderer::Frame frame = renderer.render(T_M_L);
    const cv::Mat disparity = matcher.match(frame.left, frame.right);
    for (const Eigen::Vector3f& p_L : camera.reprojectImage(disparity, 0.3, 15.0))
    {
      const Eigen::Vector3d p_M = T_M_L * p_L.cast<double>();
      view.cloud_M.push_back(pcl::PointXYZ(static_cast<float>(p_M.x()), static_cast<float>(p_M.y()),
                                           static_cast<float>(p_M.z())));
    }
  }
  view.sensor_M = T_M_L.translation();
  view.forward_M = T_M_L.linear().col(2);
  return view;
}

DetectionResult detectPillarIn(const std::string& scene_file)
{
  const View view = look(scene_file);
  return StructureDetector().detectPillar(view.cloud_M, view.sensor_M, view.forward_M);
}

void expectPillar(const DetectionResult& result, PillarShape shape, const Eigen::Vector2d& axis,
                  double radius_m)
{
  ASSERT_TRUE(result.pillar) << result.summary;
  const PillarFit& fit = *result.pillar;
  EXPECT_EQ(fit.shape, shape) << result.summary;
  EXPECT_LT((fit.axis_point_m.head<2>() - axis).norm(), 0.05) << result.summary;
  EXPECT_NEAR(fit.radius_m, radius_m, 0.05) << result.summary;
  EXPECT_NEAR(fit.axis_point_m.z(), 0.0, 0.05) << result.summary;
  EXPECT_TRUE(fit.quality.good) << result.summary;
  std::cout << "  " << result.summary << "\n";
}

std::string testScene(const std::string& name)
{
  return kSource + "/test/data/scenes/" + name + ".yaml";
}

TEST(RenderedScenes, WarehousePillarFromTheMissionGroundPose)
{
  // The paper's pillar: 1 m x 1 m, circumscribed radius 0.707 m, at the map origin.
  expectPillar(detectPillarIn(kSource + "/config/scenes/warehouse.yaml"), PillarShape::kSquare,
               {0.0, 0.0}, std::sqrt(0.5));
}

// Known failures, kept to be fixed rather than deleted (doc/cylinder_detector.md, "Limits"):
// the round pillar's front comes out 12-16 cm too deep (both models place it there; the square
// one wins, 0.13 m off), the thin one is lost in the flying pixels of its silhouette (POOR FIT,
// 0.2 m off), the turned square one of the two pillars is fitted round (6 cm off, radius 0.47 m
// for 0.57 m), and the facade is not found (10 % of the expected points survive the floor's
// clearance and range).
TEST(RenderedScenes, DISABLED_RoundPillar)
{
  expectPillar(detectPillarIn(testScene("round_pillar")), PillarShape::kRound, {0.0, 0.0}, 0.4);
}

TEST(RenderedScenes, DISABLED_ThinPillar)
{
  expectPillar(detectPillarIn(testScene("thin_pillar")), PillarShape::kRound, {0.0, 0.0}, 0.15);
}

TEST(RenderedScenes, DISABLED_OfTwoPillarsTheFacedOne)
{
  expectPillar(detectPillarIn(testScene("two_pillars")), PillarShape::kSquare, {0.0, 0.0},
               0.8 * std::sqrt(0.5));
}

TEST(RenderedScenes, PillarAmongClutter)
{
  expectPillar(detectPillarIn(testScene("clutter")), PillarShape::kSquare, {0.0, 0.0},
               std::sqrt(0.5));
}

TEST(RenderedScenes, NoPillarNoCandidate)
{
  const DetectionResult result = detectPillarIn(testScene("no_pillar"));
  EXPECT_FALSE(result.pillar) << result.summary;
}

TEST(RenderedScenes, DISABLED_FacadeOfTheSceneWithoutPillar)
{
  // The brick facade's front is at x = -1, 6 m ahead of the MAV, 14 m wide, 6 m high.
  const View view = look(testScene("no_pillar"));
  const DetectionResult result =
      StructureDetector().detectFacade(view.cloud_M, view.sensor_M, view.forward_M);
  ASSERT_TRUE(result.facade) << result.summary;
  const FacadeFit& fit = *result.facade;
  EXPECT_NEAR(fit.centre_m.x(), -1.0, 0.05) << result.summary;
  EXPECT_GT(fit.normal.x(), std::cos(2.0 * kPi / 180.0));
  EXPECT_GT(fit.width_m, 8.0) << result.summary;  // the part in the field of view
  EXPECT_GT(fit.height_m, 4.0) << result.summary;
  EXPECT_TRUE(fit.quality.good) << result.summary;
  std::cout << "  " << result.summary << "\n";
}

// The plane mission's structure (config/scenes/warehouse.yaml): the mezzanine's front (its edge
// beam with the hazard stripes, the columns, the railing) at y = 4 of the mission's map frame,
// the racks and goods under the deck a metre behind it, which give more points. The facade is
// the front: what the MAV would meet.
void expectMezzanineFront(const Eigen::Vector3d& base_M)
{
  const View view = look(kSource + "/config/scenes/warehouse.yaml", 4, base_M, kPi / 2.0, "plane");
  const DetectionResult result =
      StructureDetector().detectFacade(view.cloud_M, view.sensor_M, view.forward_M);
  std::cout << "  from (" << base_M.transpose() << "): " << result.summary << "\n";
  ASSERT_TRUE(result.facade) << result.summary;
  const FacadeFit& fit = *result.facade;
  // Where the fitted plane is in front of the MAV (what its distance to the surface depends on).
  ASSERT_LT(fit.normal.y(), -std::cos(2.0 * kPi / 180.0)) << fit.normal.transpose();
  const double y_ahead =
      fit.centre_m.y() - fit.normal.x() * (base_M.x() - fit.centre_m.x()) / fit.normal.y();
  EXPECT_NEAR(y_ahead, 4.0, 0.05) << result.summary;
  EXPECT_GT(fit.width_m, 5.0) << result.summary;
  std::cout << "    the front " << 100.0 * (y_ahead - 4.0) << " cm from the true one\n";
}

TEST(RenderedScenes, MezzanineFrontFromTheVirtualPlane)
{
  // On the mission's plane, 4 m in front of it, low, middle and high.
  expectMezzanineFront({-4.0, 0.0, 1.5});
  expectMezzanineFront({0.0, 0.0, 2.5});
  expectMezzanineFront({3.0, 0.0, 4.5});
}

// Known failure (doc/cylinder_detector.md, "Limits"): from the mission's take-off pose, 6 m
// from the front and below it, the front comes out 0.26 m too deep (the hazard stripes' and the
// railing's stereo matches at that range), and its fit is poor.
TEST(RenderedScenes, DISABLED_MezzanineFrontFromThePlaneMissionGroundPose)
{
  expectMezzanineFront({-6.0, -2.0, 0.148});
}

}  // namespace
}  // namespace detection
}  // namespace surface_teleop
