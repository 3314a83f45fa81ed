// The windowed bundle adjustment on a synthetic window: it recovers perturbed keyframe poses
// and landmarks to the noise level, keeps the held keyframe, down-weights a gross outlier and
// refuses observations outside the window.
#include "surface_teleop/odometry/window_adjustment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace surface_teleop
{
namespace odometry
{
namespace
{
struct Window
{
  vision::StereoCameraConfig camera;
  std::vector<WindowKeyframe> truth;
  std::vector<Eigen::Vector3d> points;
  std::vector<WindowObservation> observations;
};

// Five keyframes 30 cm apart turning slowly, 300 landmarks 5-9 m ahead, pixel noise
// `noise_px`; every other keyframe also matched each landmark in the right image.
Window makeWindow(double noise_px, unsigned seed)
{
  Window w;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < 5; ++k)
  {
    WindowKeyframe f;
    f.T_M_C.translation() = Eigen::Vector3d(0.3 * k, 0.05 * k, 0.0);
    f.T_M_C.linear() = Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
    f.fixed = k == 0;
    w.truth.push_back(f);
  }
  for (int j = 0; j < 300; ++j)
    w.points.emplace_back(1.5 * gauss(rng), 1.0 * gauss(rng), 5.0 + 4.0 * (j % 10) / 10.0);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 300; ++j)
    {
      const Eigen::Vector3d c = w.truth[k].T_M_C.inverse() * w.points[j];
      WindowObservation o;
      o.keyframe = k;
      o.landmark = j;
      o.pixel = Eigen::Vector2d(w.camera.fx_px * c.x() / c.z() + w.camera.cx_px,
                                w.camera.fy_px * c.y() / c.z() + w.camera.cy_px) +
                noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
      if (k % 2 == 0)
        o.right_u = w.camera.fx_px * (c.x() - w.camera.baseline_m) / c.z() + w.camera.cx_px +
                    noise_px * gauss(rng);
      w.observations.push_back(o);
    }
  return w;
}

double translationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
  return (a.inverse() * b).translation().norm();
}

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
  return Eigen::AngleAxisd((a.inverse() * b).rotation()).angle() * 180.0 / M_PI;
}

TEST(WindowAdjustmentTest, RecoversPerturbedPosesAndLandmarks)
{
  const Window w = makeWindow(0.1, 1);
  std::vector<WindowKeyframe> keyframes = w.truth;
  for (int k = 1; k < 5; ++k)
  {
    keyframes[k].T_M_C.translation() += Eigen::Vector3d(0.03, -0.02, 0.04);
    keyframes[k].T_M_C.linear() =
        Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix() *
        keyframes[k].T_M_C.linear();
  }
  std::vector<Eigen::Vector3d> points = w.points;
  std::mt19937 rng(2);
  std::normal_distribution<double> gauss(0.0, 0.05);
  for (Eigen::Vector3d& p : points)
    p += Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));

  const WindowAdjustmentResult r = adjustWindow(w.camera, w.observations, &keyframes, &points);
  ASSERT_TRUE(r.valid);
  EXPECT_GT(r.initial_rms_px, 1.0);
  EXPECT_LT(r.final_rms_px, 0.12);  // the pixel noise is 0.1
  EXPECT_EQ(translationError(keyframes[0].T_M_C, w.truth[0].T_M_C), 0.0);
  for (int k = 1; k < 5; ++k)
  {
    // From 5.4 cm off; the noise leaves 2-6 mm on the keyframes furthest from the held one.
    EXPECT_LT(translationError(keyframes[k].T_M_C, w.truth[k].T_M_C), 0.01) << k;
    EXPECT_LT(rotationErrorDeg(keyframes[k].T_M_C, w.truth[k].T_M_C), 0.05) << k;
  }
  double sum_sq = 0.0;
  for (size_t j = 0; j < points.size(); ++j)
    sum_sq += (points[j] - w.points[j]).squaredNorm();
  EXPECT_LT(std::sqrt(sum_sq / points.size()), 0.025);  // from 0.087 m
}

TEST(WindowAdjustmentTest, AGrossOutlierDoesNotDragTheWindow)
{
  Window w = makeWindow(0.1, 3);
  for (WindowObservation& o : w.observations)
    if (o.keyframe == 4 && o.landmark < 15)
      o.pixel += Eigen::Vector2d(25.0, -18.0);  // 15 tracks slid onto other corners
  std::vector<WindowKeyframe> keyframes = w.truth;
  keyframes[4].T_M_C.translation() += Eigen::Vector3d(0.02, 0.0, -0.02);
  std::vector<Eigen::Vector3d> points = w.points;
  ASSERT_TRUE(adjustWindow(w.camera, w.observations, &keyframes, &points).valid);
  EXPECT_LT(translationError(keyframes[4].T_M_C, w.truth[4].T_M_C), 0.005);
  for (const WindowObservation& o : w.observations)
  {
    if (o.keyframe == 4 && o.landmark < 15)
    {
      EXPECT_GT(observationError(w.camera, o, keyframes[4].T_M_C, points[o.landmark]), 10.0);
    }
  }
}

TEST(WindowAdjustmentTest, AnExactWindowIsLeftWhereItIs)
{
  const Window w = makeWindow(0.0, 4);
  std::vector<WindowKeyframe> keyframes = w.truth;
  std::vector<Eigen::Vector3d> points = w.points;
  const WindowAdjustmentResult r = adjustWindow(w.camera, w.observations, &keyframes, &points);
  EXPECT_LT(r.final_rms_px, 1e-6);
  for (int k = 0; k < 5; ++k)
    EXPECT_LT(translationError(keyframes[k].T_M_C, w.truth[k].T_M_C), 1e-6);
}

TEST(WindowAdjustmentTest, ObservationsOutsideTheWindowAreRefused)
{
  Window w = makeWindow(0.1, 5);
  std::vector<WindowKeyframe> keyframes = w.truth;
  std::vector<Eigen::Vector3d> points = w.points;
  w.observations[7].keyframe = 5;
  EXPECT_THROW(adjustWindow(w.camera, w.observations, &keyframes, &points), std::invalid_argument);
  w.observations[7].keyframe = 0;
  w.observations[9].landmark = -1;
  EXPECT_THROW(adjustWindow(w.camera, w.observations, &keyframes, &points), std::invalid_argument);
  EXPECT_FALSE(adjustWindow(w.camera, {}, &keyframes, &points).valid);
}
}  // namespace
}  // namespace odometry
}  // namespace surface_teleop
