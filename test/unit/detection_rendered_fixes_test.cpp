// The structure tracker's position fixes on what the camera sees along the missions: pairs
// rendered by the simulator's camera and matched by the stereo_depth node's matcher (one pair
// per fix, as in flight), the structure detected from the mission's hover or ground pose.
//
// On the true pose a fix should be zero: what it says is the error it puts into the estimate.
// Through an estimate off by a known drift, the same cloud should give that drift back.
//
// - The plane mission's facade, the mezzanine's front (config/scenes/warehouse.yaml: its edge
//   beam with the hazard stripes, columns every 4.2 m, the railing; racks a metre behind), from
//   poses along the mission's path: low, high, at its ends, turned away in the yaw spins. The
//   front is not one plane: each view's stereo sees its own mix of the beam, the columns and the
//   railing, and the fixes on the detector's plane are off by 3.2 cm RMS, 5.8 cm at worst
//   (mean +2.0 cm: the tracker's centre of the relief is not the detector's front layer). On
//   the facade referenced on its detection cloud (where the tracker places it there, as the
//   node does): mean -0.7 cm, 2.7 cm RMS, 6.3 cm at worst (its points within 35 deg of its
//   normal; views turned away in the spins give no fix). Each fix claims at least 3 cm
//   (tracker/facade_min_std_m). Through a drift of 8 cm a fix measures 80-100 % of it with the
//   facade's gate following the fit (53-92 % with a gate fixed about the drifted estimate,
//   which takes in more clutter on one side; its true-pose fixes were 2.2 cm RMS).
//   doc/cylinder_detector.md, "Tracking" and "Limits".
// - The cylinder mission's pillar, from the orbit: within 3 cm (the detection's own offset
//   from the ground pose), and a drift is measured in full.
//
// The bounds hold the figures measured when this test was written with a margin for the noise
// draws, so that a change to the detector, the tracker or the matcher that makes them worse
// fails.
#include "detection_rendered_view.h"
#include "surface_teleop/detection/structure_detector.h"
#include "surface_teleop/detection/structure_tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace detection
{
namespace
{
constexpr double kPi = 3.14159265358979323846;
const std::string kWarehouse =
    std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/scenes/warehouse.yaml";

struct Pose
{
  Eigen::Vector3d base_M;
  double yaw_deg;
};

std::vector<Eigen::Vector3d> seenThrough(const RenderedView& view, const Eigen::Vector3d& drift_M)
{
  std::vector<Eigen::Vector3d> points;
  points.reserve(view.cloud_M.size());
  for (const pcl::PointXYZ& p : view.cloud_M)
    points.push_back(Eigen::Vector3d(p.x, p.y, p.z) + drift_M);
  return points;
}

struct Figures
{
  double sum = 0.0, sum_sq = 0.0, worst = 0.0;
  int fixes = 0;
  void add(double error_m)
  {
    sum += error_m;
    sum_sq += error_m * error_m;
    worst = std::max(worst, std::abs(error_m));
    ++fixes;
  }
  double rms() const
  {
    return std::sqrt(sum_sq / std::max(fixes, 1));
  }
  double mean() const
  {
    return sum / std::max(fixes, 1);
  }
};

// config/scenarios/plane.yaml's path on the plane y = 0 (the front at y = 4): along the bottom,
// the climb, along the top, down the middle, and the spins' headings at the top (90 deg faces
// the front).
std::vector<Pose> planeMissionPath()
{
  std::vector<Pose> path;
  for (double x : {-4.7, -2.0, 1.0, 4.0, 7.0, 9.3})
    path.push_back({{x, 0.0, 1.3}, 90.0});
  for (double z : {2.5, 3.7, 5.0})
    path.push_back({{5.4, 0.0, z}, 90.0});
  for (double x : {9.3, 7.0, 4.0, 1.0, -1.6})
    path.push_back({{x, 0.0, 5.9}, 90.0});
  for (double z : {4.4, 3.1})
    path.push_back({{1.1, 0.0, z}, 90.0});
  for (double yaw_deg : {60.0, 120.0, 45.0, 135.0, 30.0, 150.0, 20.0, 160.0})
    path.push_back({{-1.6, 0.0, 5.6}, yaw_deg});
  return path;
}

TEST(StructureFixes, TheMezzanineFrontAlongThePlaneMission)
{
  // The facade detected from the hover on the virtual plane, tracked as the plane mission
  // does (config/cylinder_detector.yaml's tracker block, onboard.launch's anchored margin).
  const RenderedView hover = renderView(kWarehouse, 4, {-4.7, 0.0, 1.3}, kPi / 2.0, "plane");
  const DetectionResult result =
      StructureDetector().detectFacade(hover.cloud_M, hover.sensor_M, hover.forward_M);
  ASSERT_TRUE(result.facade) << result.summary;
  StructureTrackerConfig config;
  config.facade_margin_m = 10.0;
  // Tracked where the tracker places it in the cloud it was detected in, as the node does
  // (reference_facade_on_detection); the detector's own plane, for comparison.
  double reference_shift = 0.0;
  std::string reason;
  const FacadeFit referenced =
      facadeReferencedOnCloud(*result.facade, seenThrough(hover, Eigen::Vector3d::Zero()),
                              hover.sensor_M, config, &reference_shift, &reason);
  ASSERT_TRUE(reason.empty()) << reason;
  std::cout << "  the facade referenced on its detection cloud: moved " << 100.0 * reference_shift
            << " cm along its normal (> 0: towards the camera)\n";
  const StructureTracker tracker(referenced, config);
  const StructureTracker detected(*result.facade, config);
  Figures on_detected;

  const std::vector<Pose> path = planeMissionPath();
  Figures true_pose;
  double least_share = 1.0, most_share = 0.0;  // of a drift that a fix measures
  std::uint64_t seed = 10;
  for (const Pose& pose : path)
  {
    const RenderedView view =
        renderView(kWarehouse, 1, pose.base_M, pose.yaw_deg * kPi / 180.0, "plane", ++seed);
    const StructureAlignment fix =
        tracker.align(seenThrough(view, Eigen::Vector3d::Zero()), view.sensor_M);
    std::cout << "  at (" << pose.base_M.transpose() << "), yaw " << pose.yaw_deg << " deg: ";
    if (!fix.valid)
    {
      std::cout << "no fix: " << fix.reason << "\n";
      continue;
    }
    true_pose.add(fix.correction_m.y());
    const StructureAlignment raw =
        detected.align(seenThrough(view, Eigen::Vector3d::Zero()), view.sensor_M);
    if (raw.valid)
      on_detected.add(raw.correction_m.y());
    // It claims what it is worth: no direction tighter than the fixes' measured 2.8 cm RMS
    // (the defaults' facade_min_std_m, 3 cm).
    const double least_variance =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(fix.covariance).eigenvalues().minCoeff();
    EXPECT_GE(std::sqrt(least_variance), 0.028);
    std::cout << "fix " << 100.0 * fix.correction_m.y() << " cm across the front (" << fix.points
              << " points " << 100.0 * fix.rms_m << " cm RMS off its plane)";
    // Through an estimate 8 cm off towards the front, and 8 cm away from it.
    for (double drift : {0.08, -0.08})
    {
      const StructureAlignment drifted =
          tracker.align(seenThrough(view, Eigen::Vector3d(0.0, drift, 0.0)), view.sensor_M);
      ASSERT_TRUE(drifted.valid) << drifted.reason;
      const double share = (fix.correction_m.y() - drifted.correction_m.y()) / drift;
      least_share = std::min(least_share, share);
      most_share = std::max(most_share, share);
      std::cout << ", " << 100.0 * share << " % of a drift of " << 100.0 * drift << " cm";
      // Along the front and up it nothing is observed: no correction there.
      EXPECT_NEAR(drifted.correction_m.x(), 0.0, 0.01);
      EXPECT_NEAR(drifted.correction_m.z(), 0.0, 0.01);
    }
    std::cout << "\n";
  }
  std::cout << "  " << true_pose.fixes << " fixes of " << path.size()
            << " views on the true pose: mean " << 100.0 * true_pose.mean() << " cm, RMS "
            << 100.0 * true_pose.rms() << " cm, worst " << 100.0 * true_pose.worst
            << " cm; a fix measures " << 100.0 * least_share << "-" << 100.0 * most_share
            << " % of a drift of 8 cm\n";
  std::cout << "  on the detector's plane instead: mean " << 100.0 * on_detected.mean()
            << " cm, RMS " << 100.0 * on_detected.rms() << " cm, worst "
            << 100.0 * on_detected.worst << " cm\n";
  // Every view sees enough of the front for a fix.
  EXPECT_EQ(true_pose.fixes, static_cast<int>(path.size()));
  // Measured on the referenced facade (moved 3.2 cm): mean -0.7 cm, 2.7 cm RMS, 6.3 cm worst,
  // 77-100 % of a drift; on the detector's plane mean +2.0 cm, 3.2 cm RMS (the bias every fix
  // carried).
  EXPECT_LT(std::abs(true_pose.mean()), 0.01);
  EXPECT_LT(true_pose.rms(), 0.03);
  EXPECT_LT(true_pose.worst, 0.07);
  EXPECT_LT(true_pose.rms(), on_detected.rms());
  EXPECT_GT(least_share, 0.7);
  EXPECT_LT(most_share, 1.1);

  // Turned away in the spins (the front only at the image's edge, its lines of sight 50-75 deg
  // off its normal) there is no fix: without the incidence limit these views gave fixes -3.9,
  // -7.5, -0.8 and +10.0 cm on the true pose, each claiming 3 cm (facade_max_incidence_deg).
  StructureTrackerConfig no_limit = config;
  no_limit.facade_max_incidence_deg = 90.0;
  const StructureTracker unlimited(referenced, no_limit);
  double worst_unlimited = 0.0;
  for (double yaw_deg : {0.0, -15.0, 180.0, 195.0})
  {
    const RenderedView view =
        renderView(kWarehouse, 1, {-1.6, 0.0, 5.6}, yaw_deg * kPi / 180.0, "plane", ++seed);
    const StructureAlignment fix =
        tracker.align(seenThrough(view, Eigen::Vector3d::Zero()), view.sensor_M);
    EXPECT_FALSE(fix.valid) << "a fix " << 100.0 * fix.correction_m.y() << " cm at yaw " << yaw_deg
                            << " deg";
    EXPECT_NE(fix.reason.find("facade_max_incidence_deg"), std::string::npos) << fix.reason;
    const StructureAlignment oblique =
        unlimited.align(seenThrough(view, Eigen::Vector3d::Zero()), view.sensor_M);
    if (oblique.valid)
      worst_unlimited = std::max(worst_unlimited, std::abs(oblique.correction_m.y()));
    std::cout << "  turned away, yaw " << yaw_deg << " deg: " << fix.reason
              << "; without the limit "
              << (oblique.valid ? std::to_string(100.0 * oblique.correction_m.y()) + " cm"
                                : oblique.reason)
              << "\n";
  }
  EXPECT_GT(worst_unlimited, 0.05);  // what the limit keeps out of the estimate
}

TEST(StructureFixes, ThePillarAroundTheCylinderMission)
{
  // The pillar detected from the cylinder mission's ground pose, tracked with the defaults.
  const RenderedView ground = renderView(kWarehouse);
  const DetectionResult result =
      StructureDetector().detectPillar(ground.cloud_M, ground.sensor_M, ground.forward_M);
  ASSERT_TRUE(result.pillar) << result.summary;
  const StructureTracker tracker(*result.pillar);

  // The orbit of config/surfaces/cylinder.yaml (4.5 m from the axis), facing the pillar, at
  // heights between 1.5 and 4.5 m.
  Figures true_pose;
  double worst_drifted = 0.0;
  std::uint64_t seed = 40;
  int views = 0;
  for (double angle_deg = 180.0; angle_deg < 540.0; angle_deg += 30.0, ++views)
  {
    const double a = angle_deg * kPi / 180.0;
    const Eigen::Vector3d base(4.5 * std::cos(a), 4.5 * std::sin(a),
                               1.5 + 3.0 * std::abs(std::sin(0.5 * a)));
    const RenderedView view = renderView(kWarehouse, 1, base, a + kPi, "cylinder", ++seed);
    const StructureAlignment fix =
        tracker.align(seenThrough(view, Eigen::Vector3d::Zero()), view.sensor_M);
    if (!fix.valid)
    {
      std::cout << "  at " << angle_deg << " deg: no fix: " << fix.reason << "\n";
      continue;
    }
    EXPECT_EQ(fix.observed_directions, 2);  // two faces, or a corner, are in view
    const Eigen::Vector2d error = fix.correction_m.head<2>();
    true_pose.add(error.norm());
    const Eigen::Vector3d drift(0.06, -0.05, 0.0);
    const StructureAlignment drifted = tracker.align(seenThrough(view, drift), view.sensor_M);
    ASSERT_TRUE(drifted.valid) << drifted.reason;
    const double off = (drifted.correction_m.head<2>() - (error - drift.head<2>())).norm();
    worst_drifted = std::max(worst_drifted, off);
    std::cout << "  at " << angle_deg << " deg: fix (" << 100.0 * error.transpose()
              << ") cm; through a drift of (6, -5) cm " << 100.0 * off << " cm off it\n";
  }
  std::cout << "  " << true_pose.fixes << " fixes of " << views << " views on the true pose: RMS "
            << 100.0 * true_pose.rms() << " cm, worst " << 100.0 * true_pose.worst
            << " cm; through the drift at worst " << 100.0 * worst_drifted << " cm off\n";
  EXPECT_EQ(true_pose.fixes, views);
  // Measured 2.1 cm RMS, 3.0 cm worst (the detection's offset), 0.8 cm through the drift.
  EXPECT_LT(true_pose.rms(), 0.03);
  EXPECT_LT(true_pose.worst, 0.045);
  EXPECT_LT(worst_drifted, 0.015);
}

double medianOf(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(StructureFixes, AnAnchoredFacadeReferencedOverTheViewsAlongThePath)
{
  // The plane mission's anchor (onboard.launch detector_anchor:=true): the facade faces along
  // the plan and lies where the plan puts it, 4 m behind the hover (the front at y = 4 is its
  // beam's face; the columns' faces are 7.5 cm behind it). From three hovers along the bottom
  // row. Each fix's error on the true pose is the tracked facade's offset from the view's fit.
  StructureTrackerConfig config;
  config.facade_margin_m = 10.0;
  const Eigen::Vector3d plan_normal(0.0, -1.0, 0.0);  // from the front to the plane y = 0
  const std::vector<Pose> path = planeMissionPath();
  // Each path view's fit (Huber centre) from the true front, and from its own front layer.
  // (Its points fit no better than the detection's, 8-12 cm RMS: max_rms_detection_ratio.)
  FitQuality relief_quality;
  relief_quality.rms_residual_m = 0.1;
  const FacadeFit true_front{Eigen::Vector3d(0.0, 4.0, 3.0),
                             plan_normal,
                             Eigen::Vector3d(1.0, 0.0, 0.0),
                             22.0,
                             6.0,
                             4.0,
                             relief_quality};
  const StructureTracker on_true_front(true_front, config);
  std::vector<double> fit_from_front, relief;
  std::uint64_t seed = 100;
  for (const Pose& pose : path)
  {
    const RenderedView view =
        renderView(kWarehouse, 1, pose.base_M, pose.yaw_deg * kPi / 180.0, "plane", ++seed);
    const StructureAlignment a =
        on_true_front.align(seenThrough(view, Eigen::Vector3d::Zero()), view.sensor_M);
    if (!a.valid)
      continue;
    ASSERT_TRUE(std::isfinite(a.front_layer_m));
    fit_from_front.push_back(-plan_normal.dot(a.correction_m));
    relief.push_back(-a.front_layer_m);
  }
  ASSERT_GE(fit_from_front.size(), 16u);
  // Every fix's error with the facade tracked `offset` in front of the true front.
  const auto figuresFor = [&](double offset)
  {
    Figures f;
    for (double d : fit_from_front)
      f.add(offset - d);
    return f;
  };
  double rms_before = 0.0, rms_after = 0.0, rms_own_front = 0.0;
  for (double accept_x : {-4.7, -5.8, -3.0})
  {
    const Eigen::Vector3d hover_base(accept_x, 0.0, 1.3);
    const RenderedView hover = renderView(kWarehouse, 4, hover_base, kPi / 2.0, "plane", ++seed);
    const DetectionResult result =
        StructureDetector().detectFacade(hover.cloud_M, hover.sensor_M, hover.forward_M);
    ASSERT_TRUE(result.facade) << result.summary;
    std::string reason;
    const FacadeFit turned = facadeParallelTo(*result.facade, plan_normal, 0.1, &reason);
    ASSERT_TRUE(reason.empty()) << reason;
    double anchor_shift = 0.0, shift = 0.0, relief_0 = 0.0;
    const FacadeFit anchored = facadeAnchoredOnPlan(turned, hover_base, 4.0, &anchor_shift);
    EXPECT_NEAR(anchored.normal.dot(anchored.centre_m - true_front.centre_m), 0.0, 1e-9);
    facadeReferencedOnCloud(turned, seenThrough(hover, Eigen::Vector3d::Zero()), hover.sensor_M,
                            config, &shift, &reason, &relief_0);
    ASSERT_TRUE(reason.empty()) << reason;
    // Before: the anchored facade moved by the detection cloud's fit from the detector's plane,
    // which may lie on any of the relief's layers. Now: by the fit's offset from the front
    // layer, in the detection cloud alone or as the median over it and the path's first views.
    const Figures before = figuresFor(shift);
    const Figures one_view = figuresFor(relief_0);
    std::vector<double> offsets{relief_0};
    for (std::size_t k = 0; k < relief.size() && offsets.size() < 15; ++k)
      offsets.push_back(relief[k]);
    const Figures over_views = figuresFor(medianOf(offsets));
    // Each fix with its own view's front layer put on the front (the node's own_front_limit_m
    // default, 4 cm), on the reference over the views.
    FacadeReference reference(15, 1.0);
    reference.add(relief_0, hover.sensor_M);
    for (std::size_t k = 0; k < relief.size(); ++k)
      reference.add(relief[k], Eigen::Vector3d(static_cast<double>(k), 0.0, 0.0));  // 1 m apart
    ASSERT_NEAR(reference.offset_m(), medianOf(offsets), 1e-12);
    Figures own_front;
    for (std::size_t k = 0; k < fit_from_front.size(); ++k)
      own_front.add(reference.offset_m() - fit_from_front[k] +
                    reference.ownFrontCorrection_m(relief[k], 0.04));
    std::cout << "  hover at x = " << accept_x << " m: the detector's plane "
              << -100.0 * anchor_shift << " cm from the front, the fit " << 100.0 * shift
              << " cm from it and " << 100.0 * relief_0
              << " cm from the front layer; the fixes' errors on the true pose (mean, RMS, worst): "
                 "before "
              << 100.0 * before.mean() << " / " << 100.0 * before.rms() << " / "
              << 100.0 * before.worst << " cm, on the detection cloud's front layer "
              << 100.0 * one_view.mean() << " / " << 100.0 * one_view.rms() << " / "
              << 100.0 * one_view.worst << " cm, over " << offsets.size() << " views "
              << 100.0 * over_views.mean() << " / " << 100.0 * over_views.rms() << " / "
              << 100.0 * over_views.worst << " cm, each on its own front layer "
              << 100.0 * own_front.mean() << " / " << 100.0 * own_front.rms() << " / "
              << 100.0 * own_front.worst << " cm\n";
    rms_before += before.rms() / 3.0;
    rms_after += over_views.rms() / 3.0;
    // Measured: before 4.8 / 3.3 / 3.4 cm RMS (mean +4.2 / +2.4 / +2.5 cm), over 15 views
    // 2.3 cm RMS from each, mean within 0.6 cm, worst 4.6-4.7 cm; each fix on its own front
    // layer 1.0 cm RMS, mean -0.75 cm (the hazard stripes, 1 cm in front of the beam, are the
    // front layer where they are in view), worst 3.0 cm.
    EXPECT_LT(std::abs(over_views.mean()), 0.012);
    EXPECT_LT(over_views.rms(), 0.025);
    EXPECT_LT(over_views.worst, 0.055);
    EXPECT_LT(std::abs(own_front.mean()), 0.012);
    EXPECT_LT(own_front.rms(), 0.015);
    EXPECT_LT(own_front.worst, 0.04);
    rms_own_front += own_front.rms() / 3.0;
  }
  EXPECT_LT(rms_after, rms_before - 0.005);
  EXPECT_LT(rms_own_front, rms_after - 0.005);
}

}  // namespace
}  // namespace detection
}  // namespace surface_teleop
