// The structure tracker: a cloud seen through a drifted estimate lies off the accepted
// structure by the drift; the tracker measures it along the directions the visible faces
// constrain, and refuses what is not the structure.
#include "surface_teleop/detection/structure_tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace detection
{
namespace
{
// The warehouse's pillar: 1 m x 1 m, axis at the origin, faces along x and y.
PillarFit squarePillar()
{
  PillarFit fit;
  fit.shape = PillarShape::kSquare;
  fit.axis_point_m = Eigen::Vector3d::Zero();
  fit.side_m = 1.0;
  fit.radius_m = std::sqrt(0.5);
  fit.yaw_rad = 0.0;
  fit.height_m = 6.0;
  return fit;
}

// Points of the true structure's surface visible from `sensor` (every surface point whose
// outward normal faces it), with stereo-like noise, then shifted by `drift` (what an estimate
// off by `drift` makes of them).
std::vector<Eigen::Vector3d> seen(const StructureTracker& truth, const Eigen::Vector3d& sensor,
                                  const Eigen::Vector3d& drift, double noise_m, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  std::vector<Eigen::Vector3d> points;
  // Sample a box around the structure densely and keep what lies on its surface.
  for (double x = -6.0; x <= 6.0; x += 0.02)
    for (double y = -6.0; y <= 6.0; y += 0.02)
    {
      Eigen::Vector3d g;
      const Eigen::Vector3d p(x, y, 0.0);
      if (std::abs(truth.signedDistance(p, &g)) > 0.01)
        continue;
      if (g.dot(sensor - p) <= 0.0)
        continue;  // a face turned away
      for (double z = 0.5; z <= 3.0; z += 0.25)
      {
        const Eigen::Vector3d q(x, y, z);
        points.push_back(q + drift + noise(rng) * (sensor - q).normalized());
      }
    }
  return points;
}

TEST(StructureTracker, MeasuresTheDriftAcrossBothFacesOfASquarePillarSeenAtItsCorner)
{
  const StructureTracker tracker(squarePillar());
  // At 45 deg: two faces visible, both horizontal directions constrained.
  const Eigen::Vector3d sensor(-3.0, -3.0, 1.5);
  const Eigen::Vector3d drift(0.06, -0.04, 0.05);
  const StructureAlignment a = tracker.align(seen(tracker, sensor, drift, 0.02, 1), sensor);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_EQ(a.observed_directions, 2);
  EXPECT_NEAR(a.correction_m.x(), -drift.x(), 0.01);
  EXPECT_NEAR(a.correction_m.y(), -drift.y(), 0.01);
  EXPECT_NEAR(a.correction_m.z(), 0.0, 1e-6);  // a vertical pillar says nothing about height
  EXPECT_GT(a.covariance(2, 2), 100.0);
  EXPECT_LE(std::sqrt(a.covariance(0, 0)), 0.02);
  EXPECT_LE(a.rms_m, 0.03);
}

TEST(StructureTracker, OneFaceConstrainsOnlyItsNormal)
{
  const StructureTracker tracker(squarePillar());
  // Facing the -x face head on: the side faces are edge-on (not in the cloud).
  const Eigen::Vector3d sensor(-4.0, 0.0, 1.5);
  const Eigen::Vector3d drift(0.05, 0.08, 0.0);
  const StructureAlignment a = tracker.align(seen(tracker, sensor, drift, 0.02, 2), sensor);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_EQ(a.observed_directions, 1);
  EXPECT_NEAR(a.correction_m.x(), -drift.x(), 0.01);
  EXPECT_NEAR(a.correction_m.y(), 0.0, 1e-3);  // along the face: not observed, not moved
  EXPECT_GT(a.covariance(1, 1), 100.0);
}

TEST(StructureTracker, RoundPillarAndFacade)
{
  PillarFit round;
  round.shape = PillarShape::kRound;
  round.radius_m = 0.4;
  round.side_m = 0.8;
  const StructureTracker pillar(round);
  const Eigen::Vector3d sensor(0.0, -2.5, 1.5);
  const Eigen::Vector3d drift(-0.03, 0.07, 0.0);
  const StructureAlignment a = pillar.align(seen(pillar, sensor, drift, 0.015, 3), sensor);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_NEAR(a.correction_m.y(), -drift.y(), 0.01);  // radial: well observed
  EXPECT_GE(a.observed_directions, 1);
  if (a.observed_directions == 2)  // tangential, from the curvature of the visible arc
  {
    EXPECT_NEAR(a.correction_m.x(), -drift.x(), 0.02);
  }

  FacadeFit facade;
  facade.centre_m = Eigen::Vector3d(0.0, 2.0, 1.5);
  facade.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  facade.u1 = Eigen::Vector3d(1.0, 0.0, 0.0);
  facade.width_m = 6.0;
  facade.height_m = 3.0;
  const StructureTracker wall(facade);
  std::vector<Eigen::Vector3d> points;
  for (double x = -3.0; x <= 3.0; x += 0.05)
    for (double z = 0.5; z <= 3.0; z += 0.05)
      points.emplace_back(x + 0.1, 2.0 - 0.04, z);  // seen 4 cm nearer, shifted along it too
  const StructureAlignment w = wall.align(points, Eigen::Vector3d(0.0, -2.0, 1.5));
  ASSERT_TRUE(w.valid) << w.reason;
  EXPECT_EQ(w.observed_directions, 1);
  EXPECT_NEAR(w.correction_m.y(), 0.04, 1e-3);
  EXPECT_NEAR(w.correction_m.x(), 0.0, 1e-6);
}

TEST(StructureTracker, AFacadeAnchoredOnThePlanCorrectsTheDriftBeforeTheAccept)
{
  // Given a facade truly at y = 4 and the planned plane 4 m in front of it (y = 0), and an
  // estimate off by `drift` since take-off (12 cm away from the facade): the MAV, on the planned
  // plane by its estimate, is truly 3.88 m from the facade, and sees it (through the estimate)
  // at y = 3.88
  const Eigen::Vector3d drift(0.0, -0.12, 0.0);
  FacadeFit seen_fit;
  seen_fit.centre_m = Eigen::Vector3d(0.0, 4.0, 2.5) + drift;
  seen_fit.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  seen_fit.u1 = Eigen::Vector3d(1.0, 0.0, 0.0);
  seen_fit.width_m = 8.0;
  seen_fit.height_m = 3.0;
  const Eigen::Vector3d reference(1.0, 0.0, 2.0);  // the controller's, on the planned plane
  // When the facade is anchored on the plan
  double shift = 0.0;
  const FacadeFit anchored = facadeAnchoredOnPlan(seen_fit, reference, 4.0, &shift);
  // Then it lies where the plan puts it, 4 m behind the planned plane, moved along its normal
  EXPECT_NEAR(anchored.centre_m.y(), 4.0, 1e-9);
  EXPECT_NEAR(anchored.centre_m.x(), seen_fit.centre_m.x(), 1e-9);
  EXPECT_NEAR(anchored.centre_m.z(), seen_fit.centre_m.z(), 1e-9);
  EXPECT_NEAR(shift, -0.12, 1e-9);  // along its normal: 12 cm away from the MAV
  // and a cloud seen through the drifted estimate gives the correction that undoes the drift
  std::vector<Eigen::Vector3d> points;
  for (double x = -3.0; x <= 3.0; x += 0.05)
    for (double z = 1.0; z <= 4.0; z += 0.05)
      points.push_back(Eigen::Vector3d(x, 4.0, z) + drift);
  const StructureAlignment a = StructureTracker(anchored).align(points, reference);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_NEAR(a.correction_m.y(), -drift.y(), 1e-3);
  // while the facade where it was seen only holds the estimate where it is
  const StructureAlignment held = StructureTracker(seen_fit).align(points, reference);
  ASSERT_TRUE(held.valid) << held.reason;
  EXPECT_NEAR(held.correction_m.y(), 0.0, 1e-3);
}

// A facade along x at y = 4 facing -y (towards the MAV on y = 0), 6 m x 3 m about z = 2.5, whose
// detection fitted with `rms_m` (its relief).
FacadeFit facadeAtY4(double rms_m)
{
  FacadeFit facade;
  facade.centre_m = Eigen::Vector3d(0.0, 4.0, 2.5);
  facade.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  facade.u1 = Eigen::Vector3d(1.0, 0.0, 0.0);
  facade.width_m = 6.0;
  facade.height_m = 3.0;
  facade.distance_m = 4.0;
  facade.quality.rms_residual_m = rms_m;
  return facade;
}

// A facade with relief, as the mezzanine's front: a beam on the detected plane y = 4 and, within
// the gate, parts 12 cm in front of it (a railing, the goods on the deck's edge) and 20 cm behind
// it (the columns' sides), unevenly: their Huber centre is not the plane.
std::vector<Eigen::Vector3d> facadeWithRelief(const Eigen::Vector3d& drift, double x0, double x1,
                                              unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Eigen::Vector3d> points;
  for (double x = x0; x <= x1; x += 0.04)
    for (double z = 1.0; z <= 4.0; z += 0.04)
    {
      // Bands along the facade: 40 % beam, 45 % in front, 15 % behind (per 1 m of it).
      const double phase = std::fmod(x - x0, 1.0);
      const double depth = phase < 0.4 ? 0.0 : (phase < 0.85 ? -0.12 : 0.2);
      points.push_back(Eigen::Vector3d(x, 4.0 + depth + noise(rng), z) + drift);
    }
  return points;
}

TEST(StructureTracker, AFacadeWithReliefIsTrackedWhereTheTrackerSeesItInItsDetectionCloud)
{
  // Given the detector's plane on the beam (y = 4) and the cloud it was found in, seen from the
  // true pose
  const FacadeFit detected = facadeAtY4(0.08);  // the relief, as the mezzanine's front fits
  const Eigen::Vector3d sensor(0.0, 0.0, 2.0);
  const std::vector<Eigen::Vector3d> detection_cloud =
      facadeWithRelief(Eigen::Vector3d::Zero(), -3.0, 3.0, 7);
  // the tracker on the detector's plane says the true pose is off: the relief's centre is in
  // front of the beam
  const StructureAlignment raw = StructureTracker(detected).align(detection_cloud, sensor);
  ASSERT_TRUE(raw.valid) << raw.reason;
  EXPECT_GT(raw.correction_m.y(), 0.01);
  // When the facade is referenced on its detection cloud
  double shift = 0.0;
  std::string reason = "not cleared";
  const FacadeFit referenced = facadeReferencedOnCloud(detected, detection_cloud, sensor,
                                                       StructureTrackerConfig(), &shift, &reason);
  EXPECT_TRUE(reason.empty()) << reason;
  // Then it moved along its normal only, towards the sensor, by what the tracker measured
  EXPECT_NEAR(shift, raw.correction_m.y(), 0.01);
  EXPECT_NEAR(referenced.centre_m.y(), 4.0 - shift, 1e-9);
  EXPECT_NEAR(referenced.centre_m.x(), 0.0, 1e-9);
  EXPECT_NEAR(referenced.centre_m.z(), 2.5, 1e-9);
  EXPECT_NEAR(referenced.distance_m, 4.0 - shift, 1e-9);
  EXPECT_EQ(referenced.normal, detected.normal);
  EXPECT_EQ(referenced.width_m, detected.width_m);
  const StructureTracker tracker(referenced);
  // the detection cloud needs no correction any more
  const StructureAlignment again = tracker.align(detection_cloud, sensor);
  ASSERT_TRUE(again.valid) << again.reason;
  EXPECT_NEAR(again.correction_m.y(), 0.0, 0.002);
  // another view of the same facade from the true pose (another stretch of it, seen from 2 m
  // along, other noise) needs none either, and one through an estimate 5 cm off gives the drift
  // back
  const Eigen::Vector3d along(2.0, 0.0, 2.0);
  const StructureAlignment other =
      tracker.align(facadeWithRelief(Eigen::Vector3d::Zero(), -1.0, 5.0, 8), along);
  ASSERT_TRUE(other.valid) << other.reason;
  EXPECT_NEAR(other.correction_m.y(), 0.0, 0.005);
  const Eigen::Vector3d drift(0.0, -0.05, 0.0);
  const StructureAlignment drifted = tracker.align(facadeWithRelief(drift, -1.0, 5.0, 9), along);
  ASSERT_TRUE(drifted.valid) << drifted.reason;
  EXPECT_NEAR(drifted.correction_m.y(), -drift.y(), 0.015);
  // while the detector's plane puts every such fix off by the relief's centre
  const StructureAlignment raw_other = StructureTracker(detected).align(
      facadeWithRelief(Eigen::Vector3d::Zero(), -1.0, 5.0, 8), along);
  ASSERT_TRUE(raw_other.valid) << raw_other.reason;
  EXPECT_GT(std::abs(raw_other.correction_m.y()), 0.01);

  // A detection cloud with nothing on the facade: the facade stays as detected, and why
  const std::vector<Eigen::Vector3d> nothing(10, Eigen::Vector3d(0.0, 1.0, 2.0));
  const FacadeFit unmoved =
      facadeReferencedOnCloud(detected, nothing, sensor, StructureTrackerConfig(), &shift, &reason);
  EXPECT_EQ(unmoved.centre_m, detected.centre_m);
  EXPECT_EQ(shift, 0.0);
  EXPECT_NE(reason.find("min_points"), std::string::npos) << reason;
}

// A facade whose front is a beam (a third of the points, y = 4) with columns 7.5 cm behind it
// (the rest), as the mezzanine's front: the tracker's fit lies between the two.
std::vector<Eigen::Vector3d> beamAndColumns(const Eigen::Vector3d& drift, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.015);
  std::vector<Eigen::Vector3d> points;
  for (double x = -3.0; x <= 3.0; x += 0.04)
    for (double z = 1.0; z <= 4.0; z += 0.04)
    {
      const double depth = z > 3.0 ? 0.0 : 0.075;
      points.push_back(Eigen::Vector3d(x, 4.0 + depth + noise(rng), z) + drift);
    }
  return points;
}

TEST(StructureTracker, EachViewOfAFacadeSaysHowFarItsFitLiesBehindItsFrontWhateverTheDrift)
{
  const StructureTracker tracker(facadeAtY4(0.08));
  const Eigen::Vector3d sensor(0.0, 0.0, 2.5);
  double first = std::nan("");
  unsigned seed = 20;
  for (double drift : {0.0, 0.05, -0.08})
  {
    const StructureAlignment a =
        tracker.align(beamAndColumns(Eigen::Vector3d(0.0, drift, 0.0), ++seed), sensor);
    ASSERT_TRUE(a.valid) << a.reason;
    ASSERT_TRUE(std::isfinite(a.front_layer_m));
    // The fit lies y_fit = 4 - correction in the cloud, the beam at 4 + drift; along the normal
    // (-y) the front layer is (4 + drift - y_fit) in front of the fit.
    const double beam_from_fit = -(drift + a.correction_m.y());
    EXPECT_NEAR(a.front_layer_m, beam_from_fit, 0.01) << "drift " << drift;
    EXPECT_GT(a.front_layer_m, 0.03);  // the columns pull the fit behind the beam
    if (std::isnan(first))
      first = a.front_layer_m;
    EXPECT_NEAR(a.front_layer_m, first, 0.005) << "drift " << drift;  // the drift cancels
  }
  // The detection cloud says the same when the facade is referenced on it
  double shift = 0.0, relief = 0.0;
  std::string reason;
  facadeReferencedOnCloud(facadeAtY4(0.08), beamAndColumns(Eigen::Vector3d::Zero(), 30), sensor,
                          StructureTrackerConfig(), &shift, &reason, &relief);
  ASSERT_TRUE(reason.empty()) << reason;
  EXPECT_NEAR(relief, -first, 0.005);
  EXPECT_NEAR(shift, relief, 0.01);  // the detected plane was on the beam
  // and NaN when it gives no alignment; a pillar has no front layer
  const std::vector<Eigen::Vector3d> nothing(10, Eigen::Vector3d(0.0, 1.0, 2.0));
  facadeReferencedOnCloud(facadeAtY4(0.08), nothing, sensor, StructureTrackerConfig(), &shift,
                          &reason, &relief);
  EXPECT_TRUE(std::isnan(relief));
  const StructureTracker pillar(squarePillar());
  const Eigen::Vector3d corner_view(-3.0, -3.0, 2.0);
  const StructureAlignment at_pillar =
      pillar.align(seen(pillar, corner_view, Eigen::Vector3d::Zero(), 0.01, 3), corner_view);
  ASSERT_TRUE(at_pillar.valid) << at_pillar.reason;
  EXPECT_TRUE(std::isnan(at_pillar.front_layer_m));
}

TEST(FacadeReference, TakesTheMedianOfViewsSpreadAlongTheFacade)
{
  FacadeReference reference(4, 1.0);
  EXPECT_TRUE(std::isnan(reference.offset_m()));
  // The detection cloud's view, then views along the facade
  EXPECT_TRUE(reference.add(-0.09, Eigen::Vector3d(-4.7, 0.0, 1.3)));
  EXPECT_DOUBLE_EQ(reference.offset_m(), -0.09);
  // a view from the same spot (a hover, a spin) adds nothing: it sees the same mix
  EXPECT_FALSE(reference.add(-0.01, Eigen::Vector3d(-4.2, 0.0, 1.3)));
  EXPECT_EQ(reference.views(), 1u);
  EXPECT_TRUE(reference.add(-0.02, Eigen::Vector3d(-2.0, 0.0, 1.3)));
  EXPECT_DOUBLE_EQ(reference.offset_m(), -0.055);                             // the median of two
  EXPECT_FALSE(reference.add(std::nan(""), Eigen::Vector3d(0.0, 0.0, 1.3)));  // no front layer
  EXPECT_TRUE(reference.add(-0.03, Eigen::Vector3d(1.0, 0.0, 1.3)));
  // one view's outlier does not move the median far
  EXPECT_DOUBLE_EQ(reference.offset_m(), -0.03);
  EXPECT_FALSE(reference.complete());
  EXPECT_TRUE(reference.add(-0.04, Eigen::Vector3d(4.0, 0.0, 1.3)));
  EXPECT_DOUBLE_EQ(reference.offset_m(), -0.035);
  EXPECT_TRUE(reference.complete());
  // full: the reference stays
  EXPECT_FALSE(reference.add(0.2, Eigen::Vector3d(7.0, 0.0, 1.3)));
  EXPECT_DOUBLE_EQ(reference.offset_m(), -0.035);
  // A view's own front layer: its offset from the median, within the limit
  EXPECT_DOUBLE_EQ(reference.ownFrontCorrection_m(-0.055, 0.04), -0.02);
  EXPECT_DOUBLE_EQ(reference.ownFrontCorrection_m(-0.135, 0.04), -0.04);  // another layer
  EXPECT_DOUBLE_EQ(reference.ownFrontCorrection_m(0.1, 0.04), 0.04);
  EXPECT_EQ(reference.ownFrontCorrection_m(-0.055, 0.0), 0.0);  // off
  EXPECT_EQ(reference.ownFrontCorrection_m(std::nan(""), 0.04), 0.0);
  EXPECT_EQ(FacadeReference(3, 1.0).ownFrontCorrection_m(-0.05, 0.04), 0.0);  // no view yet
  EXPECT_THROW(FacadeReference(0, 1.0), std::invalid_argument);
  EXPECT_THROW(FacadeReference(3, -1.0), std::invalid_argument);
}

TEST(StructureTracker, AFacadesGateFollowsTheFitSoThatADriftIsMeasuredInFull)
{
  // Given a front of which a third lies on its plane (the beam) and the rest spreads evenly over
  // 35 cm either side of it (columns, a railing, what stands behind), seen through an estimate
  // off by a drift
  const FacadeFit facade = facadeAtY4(0.2);  // as such a front fits
  const Eigen::Vector3d sensor(0.0, 0.0, 2.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> depth(-0.35, 0.35);
  std::vector<Eigen::Vector3d> truth;
  for (double x = -3.0; x <= 3.0; x += 0.05)
    for (double z = 1.0; z <= 4.0; z += 0.05)
      truth.emplace_back(x, 4.0 + (std::fmod(z, 0.15) < 0.05 ? 0.0 : depth(rng)), z);
  for (const double drift_y : {-0.15, 0.15, -0.05})
  {
    std::vector<Eigen::Vector3d> seen_points = truth;
    for (Eigen::Vector3d& p : seen_points)
      p.y() += drift_y;
    // When the gate follows the fit (the default), the fix gives the drift back
    const StructureAlignment followed = StructureTracker(facade).align(seen_points, sensor);
    ASSERT_TRUE(followed.valid) << followed.reason;
    // (measured: 99-101 % of it; 84-90 % with a fixed gate)
    EXPECT_NEAR(followed.correction_m.y(), -drift_y, 0.005) << "drift " << drift_y;
    // while a gate fixed about the estimate loses the relief on one side and measures a fraction
    StructureTrackerConfig fixed_gate;
    fixed_gate.facade_gate_follows_fit = false;
    const StructureAlignment fixed =
        StructureTracker(facade, fixed_gate).align(seen_points, sensor);
    ASSERT_TRUE(fixed.valid) << fixed.reason;
    EXPECT_LT(std::abs(fixed.correction_m.y()), 0.93 * std::abs(drift_y)) << "drift " << drift_y;
  }
  // On the true pose both say nothing is off
  const StructureAlignment on_truth = StructureTracker(facade).align(truth, sensor);
  ASSERT_TRUE(on_truth.valid) << on_truth.reason;
  EXPECT_NEAR(on_truth.correction_m.y(), 0.0, 0.01);
}

TEST(StructureTracker, AnAnchoredFacadeFacesAlongThePlannedPlane)
{
  // Given a facade truly along x at y = 4, seen from its west end with its heading 0.7 deg off
  // (as one view of the mezzanine's front gave), and the MAV at its east end, 15 m along
  const double off_rad = 0.7 * 3.14159265358979323846 / 180.0;
  FacadeFit seen_fit;
  seen_fit.centre_m = Eigen::Vector3d(-5.0, 4.0, 2.5);
  seen_fit.normal = Eigen::Vector3d(std::sin(off_rad), -std::cos(off_rad), 0.0);
  seen_fit.u1 = Eigen::Vector3d::UnitZ().cross(seen_fit.normal);
  seen_fit.width_m = 9.0;
  seen_fit.height_m = 4.0;
  StructureTrackerConfig config;
  config.facade_margin_m = 10.0;
  std::vector<Eigen::Vector3d> east_end;
  for (double x = 7.0; x <= 12.0; x += 0.05)
    for (double z = 1.0; z <= 4.0; z += 0.05)
      east_end.emplace_back(x, 4.0, z);
  const Eigen::Vector3d sensor(9.5, 0.0, 2.0);
  // the seen heading puts the facade there 18 cm deep: a fix on the true pose says 18 cm
  const StructureAlignment on_seen = StructureTracker(seen_fit, config).align(east_end, sensor);
  ASSERT_TRUE(on_seen.valid) << on_seen.reason;
  EXPECT_GT(std::abs(on_seen.correction_m.y()), 0.15);
  // When it is turned to face along the planned plane's normal (u1 x u2 of the plan: -y)
  std::string reason = "not cleared";
  const FacadeFit turned =
      facadeParallelTo(seen_fit, Eigen::Vector3d(0.0, -1.0, 0.0), 0.1, &reason);
  EXPECT_TRUE(reason.empty()) << reason;
  // Then it turned about its centre, u1 x z still its normal, and the fix there is nil
  EXPECT_NEAR((turned.normal - Eigen::Vector3d(0.0, -1.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((turned.u1.cross(Eigen::Vector3d::UnitZ()) - turned.normal).norm(), 0.0, 1e-12);
  EXPECT_EQ(turned.centre_m, seen_fit.centre_m);
  EXPECT_EQ(turned.width_m, seen_fit.width_m);
  const StructureAlignment on_plan = StructureTracker(turned, config).align(east_end, sensor);
  ASSERT_TRUE(on_plan.valid) << on_plan.reason;
  EXPECT_NEAR(on_plan.correction_m.y(), 0.0, 1e-3);

  // A plan facing elsewhere than the facade (beyond the angle allowed), or not horizontal:
  // the facade keeps its seen heading, and why
  const FacadeFit kept = facadeParallelTo(seen_fit, Eigen::Vector3d(1.0, -1.0, 0.0), 0.1, &reason);
  EXPECT_EQ(kept.normal, seen_fit.normal);
  EXPECT_NE(reason.find("deg off the planned plane"), std::string::npos) << reason;
  facadeParallelTo(seen_fit, Eigen::Vector3d(0.0, 0.0, 1.0), 0.1, &reason);
  EXPECT_NE(reason.find("not horizontal"), std::string::npos) << reason;
}

// A flat facade's points at y = 4 between x0 and x1, z 1-4 m, through `drift`.
std::vector<Eigen::Vector3d> flatFacade(double x0, double x1, const Eigen::Vector3d& drift)
{
  std::vector<Eigen::Vector3d> points;
  for (double x = x0; x <= x1; x += 0.05)
    for (double z = 1.0; z <= 4.0; z += 0.05)
      points.push_back(Eigen::Vector3d(x, 4.0, z) + drift);
  return points;
}

TEST(StructureTracker, AFacadeSeenObliquelyGivesNoFixAndSaysWhy)
{
  // Given a facade 4 m ahead, seen from 6 m along it (a view turned away from it in a spin):
  // every point's line of sight is 37-66 deg off its normal
  const FacadeFit facade = facadeAtY4(0.0);
  const std::vector<Eigen::Vector3d> points = flatFacade(-3.0, 3.0, Eigen::Vector3d::Zero());
  const Eigen::Vector3d aside(-6.0, 0.0, 2.0);
  // Then with the default limit (35 deg) there is no fix, and the reason says why
  const StructureAlignment oblique = StructureTracker(facade).align(points, aside);
  EXPECT_FALSE(oblique.valid);
  EXPECT_NE(oblique.reason.find("facade_max_incidence_deg"), std::string::npos) << oblique.reason;
  // while without a limit those points give one
  StructureTrackerConfig limit;
  limit.max_points = 100000;  // all points counted
  StructureTrackerConfig no_limit = limit;
  no_limit.facade_max_incidence_deg = 90.0;
  EXPECT_TRUE(StructureTracker(facade, no_limit).align(points, aside).valid);
  // And a frontal view uses the points within 35 deg only (|x| <= 2.8 m at 4 m), still a fix
  const Eigen::Vector3d front(0.0, 0.0, 2.0);
  const StructureAlignment frontal = StructureTracker(facade, limit).align(points, front);
  ASSERT_TRUE(frontal.valid) << frontal.reason;
  const StructureAlignment all = StructureTracker(facade, no_limit).align(points, front);
  EXPECT_LT(frontal.points, all.points);
  EXPECT_GT(frontal.points, 0.8 * all.points);
}

TEST(StructureTracker, AFacadeFixAllowsForTheHeadingErrorOfAViewToOneSide)
{
  // Given a flat facade whose fixes claim little beyond the heading's share
  StructureTrackerConfig config;
  config.facade_min_std_m = 0.005;
  config.min_std_m = 0.005;
  config.facade_heading_std_deg = 0.5;
  const StructureTracker tracker(facadeAtY4(0.0), config);
  const Eigen::Vector3d sensor(0.0, 0.0, 2.0);
  const double heading_rad = 0.5 * 3.14159265358979323846 / 180.0;
  const Eigen::Matrix3d turned =
      Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const auto& stretch : {std::make_pair(-2.0, 2.0), std::make_pair(0.5, 2.5)})
  {
    // When the camera sees it in front (x from -2 to 2 m) or to one side (0.5 to 2.5 m)
    const std::vector<Eigen::Vector3d> points =
        flatFacade(stretch.first, stretch.second, Eigen::Vector3d::Zero());
    const StructureAlignment fix = tracker.align(points, sensor);
    ASSERT_TRUE(fix.valid) << fix.reason;
    // and the estimate's heading is 0.5 deg off (the cloud turned about the camera)
    std::vector<Eigen::Vector3d> through_heading;
    for (const Eigen::Vector3d& p : points)
      through_heading.push_back(sensor + turned * (p - sensor));
    const StructureAlignment off = tracker.align(through_heading, sensor);
    ASSERT_TRUE(off.valid) << off.reason;
    const double moved = std::abs(off.correction_m.y() - fix.correction_m.y());
    const double std_across = std::sqrt(fix.covariance(1, 1));
    const double lever = 0.5 * (stretch.first + stretch.second);
    EXPECT_NEAR(std::abs(fix.lateral_lever_m), lever, 0.05);  // signed along n x z
    if (lever == 0.0)
    {
      // Then in front the heading error moves the fix by nothing and it claims its floor
      EXPECT_LT(moved, 0.001);
      EXPECT_NEAR(std_across, 0.005, 1e-4);
    }
    else
    {
      // and to one side it moves it by the heading times the lever (1.3 cm), which the fix
      // allows for: its std across the facade is the floor and that in quadrature
      EXPECT_NEAR(moved, heading_rad * lever, 0.1 * heading_rad * lever);
      EXPECT_NEAR(std_across, std::hypot(0.005, heading_rad * lever), 1e-4);
    }
    // Along and up it the fix says nothing more than before
    EXPECT_GT(std::sqrt(fix.covariance(0, 0)), 1.0);
  }
}

TEST(StructureTracker, TheFloorAndOtherStructuresDoNotPullTheFix)
{
  const StructureTracker tracker(squarePillar());
  const Eigen::Vector3d sensor(-3.0, -3.0, 1.5);
  const Eigen::Vector3d drift(0.05, 0.05, 0.0);
  std::vector<Eigen::Vector3d> points = seen(tracker, sensor, drift, 0.02, 4);
  const std::size_t on_pillar = points.size();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (std::size_t i = 0; i < on_pillar; ++i)
    points.emplace_back(u(rng), u(rng), 0.01);  // the floor
  for (std::size_t i = 0; i < on_pillar / 2; ++i)
    points.emplace_back(3.0, u(rng), 1.0 + 0.2 * u(rng));  // a wall behind
  // Stereo mismatches near the pillar: within the gate, pulled off by the Huber weights.
  for (std::size_t i = 0; i < on_pillar / 20; ++i)
    points.emplace_back(-0.5 - 0.25, -0.5 + 0.1 * u(rng), 1.5);
  const StructureAlignment a = tracker.align(points, sensor);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_NEAR(a.correction_m.x(), -drift.x(), 0.015);
  EXPECT_NEAR(a.correction_m.y(), -drift.y(), 0.015);
}

TEST(StructureTracker, RefusesWhatIsNotTheStructure)
{
  const StructureTracker tracker(squarePillar());
  const Eigen::Vector3d sensor(-3.0, -3.0, 1.5);
  // Too few points: the pillar out of view.
  std::vector<Eigen::Vector3d> few(seen(tracker, sensor, Eigen::Vector3d::Zero(), 0.02, 6));
  few.resize(20);
  StructureAlignment a = tracker.align(few, sensor);
  EXPECT_FALSE(a.valid);
  EXPECT_NE(a.reason.find("min_points"), std::string::npos) << a.reason;
  // A drift beyond max_correction_m (0.25 m, within the 0.3 m gate).
  a = tracker.align(seen(tracker, sensor, Eigen::Vector3d(0.2, 0.2, 0.0), 0.02, 7), sensor);
  EXPECT_FALSE(a.valid);
  EXPECT_NE(a.reason.find("max_correction_m"), std::string::npos) << a.reason;
  // A cloud of noise around the pillar: no structure there.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  std::vector<Eigen::Vector3d> noise;
  for (int i = 0; i < 2000; ++i)
    noise.emplace_back(u(rng), u(rng), 1.0 + u(rng));
  a = tracker.align(noise, sensor);
  EXPECT_FALSE(a.valid) << "noise taken for the pillar";
  // NaN points are skipped, not fused.
  std::vector<Eigen::Vector3d> with_nan = seen(tracker, sensor, Eigen::Vector3d::Zero(), 0.02, 9);
  with_nan.emplace_back(std::nan(""), 0.0, 1.0);
  a = tracker.align(with_nan, sensor);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_TRUE(a.correction_m.allFinite());
}

TEST(StructureTracker, ValidatesItsConfigAndModel)
{
  StructureTrackerConfig c;
  EXPECT_EQ(validate(c), "");
  c.max_correction_m = 0.5;  // beyond the gate: a fix the gate could never have seen
  EXPECT_NE(validate(c).find("max_correction_m"), std::string::npos);
  c = StructureTrackerConfig();
  c.point_sigma_m = std::nan("");
  EXPECT_NE(validate(c).find("point_sigma_m"), std::string::npos);
  c = StructureTrackerConfig();
  c.facade_max_incidence_deg = 0.0;  // no point could ever be used
  EXPECT_NE(validate(c).find("facade_max_incidence_deg"), std::string::npos);
  c = StructureTrackerConfig();
  c.facade_heading_std_deg = -1.0;
  EXPECT_NE(validate(c).find("facade_heading_std_deg"), std::string::npos);
  EXPECT_THROW(StructureTracker(squarePillar(), c), std::invalid_argument);
  c = StructureTrackerConfig();
  c.facade_layer_band_m = c.gate_m;  // one band over the whole gate: no layers
  EXPECT_NE(validate(c).find("facade_layer_band_m"), std::string::npos);
  c = StructureTrackerConfig();
  c.facade_front_layer_share = 0.0;
  EXPECT_NE(validate(c).find("facade_front_layer_share"), std::string::npos);
  PillarFit bad = squarePillar();
  bad.side_m = 0.0;
  EXPECT_THROW(StructureTracker{bad}, std::invalid_argument);
  FacadeFit flat;
  flat.normal = Eigen::Vector3d::UnitZ();  // a floor is not a facade
  flat.width_m = flat.height_m = 1.0;
  EXPECT_THROW(StructureTracker{flat}, std::invalid_argument);
}

}  // namespace
}  // namespace detection
}  // namespace surface_teleop
