// Ground-truth localization stand-in: samples come out after the configured latency, with the
// configured noise.
#include "surface_teleop/sim/odometry_noise_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace surface_teleop
{
namespace sim
{
namespace
{
OdometrySample truthAt(double t)
{
  OdometrySample sample;
  sample.stamp_s = t;
  sample.position_m = Eigen::Vector3d(t, 2.0, 1.0);
  sample.linear_velocity_body_mps = Eigen::Vector3d(1.0, 0.0, 0.0);
  return sample;
}

// No latency; the given orientation noise and constant roll / pitch bias.
OdometryNoiseModel::Config attitudeErrors(double noise_rad, double roll_rad, double pitch_rad)
{
  OdometryNoiseModel::Config config;
  config.latency_s = 0.0;
  config.orientation_noise_rad = noise_rad;
  config.orientation_bias_roll_rad = roll_rad;
  config.orientation_bias_pitch_rad = pitch_rad;
  return config;
}
}  // namespace

TEST(OdometryNoiseModel, SamplesComeOutAfterTheConfiguredLatency)
{
  OdometryNoiseModel::Config config;
  config.latency_s = 0.05;
  OdometryNoiseModel model(config);
  // Ground truth at 100 Hz; poll every 10 ms and record when each stamp appears.
  for (int k = 0; k <= 100; ++k)
  {
    const double now = 0.01 * k;
    model.push(truthAt(now), now);
    for (const OdometrySample& out : model.popReady(now))
    {
      EXPECT_NEAR(now - out.stamp_s, 0.05, 1e-6) << "stamp " << out.stamp_s;
    }
  }
}

TEST(OdometryNoiseModel, NothingComesOutBeforeTheLatency)
{
  OdometryNoiseModel::Config config;
  config.latency_s = 0.2;
  OdometryNoiseModel model(config);
  model.push(truthAt(1.0), 1.0);
  EXPECT_TRUE(model.popReady(1.19).empty());
  EXPECT_EQ(model.popReady(1.2).size(), 1u);
}

TEST(OdometryNoiseModel, PositionAndVelocityNoiseHaveTheConfiguredSpread)
{
  OdometryNoiseModel::Config config;
  config.latency_s = 0.0;
  config.position_noise_m = 0.01;
  config.velocity_noise_mps = 0.03;
  OdometryNoiseModel model(config);
  double position_sq = 0.0, velocity_sq = 0.0;
  const int samples = 20000;
  for (int k = 0; k < samples; ++k)
  {
    const OdometrySample truth = truthAt(k);
    model.push(truth, k);
    const OdometrySample out = model.popReady(k).front();
    position_sq += (out.position_m - truth.position_m).squaredNorm();
    velocity_sq += (out.linear_velocity_body_mps - truth.linear_velocity_body_mps).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(position_sq / (3.0 * samples)), 0.01, 0.0005);
  EXPECT_NEAR(std::sqrt(velocity_sq / (3.0 * samples)), 0.03, 0.0015);
}

TEST(OdometryNoiseModel, OrientationNoiseRotatesByTheConfiguredAngle)
{
  OdometryNoiseModel model(attitudeErrors(0.01, 0.0, 0.0));
  double angle_sq = 0.0;
  const int samples = 20000;
  for (int k = 0; k < samples; ++k)
  {
    model.push(truthAt(k), k);
    const OdometrySample out = model.popReady(k).front();
    const double angle = Eigen::AngleAxisd(out.orientation).angle();
    angle_sq += angle * angle;
  }
  // The rotation vector has three components of sigma each.
  EXPECT_NEAR(std::sqrt(angle_sq / samples), 0.01 * std::sqrt(3.0), 0.001);
}

TEST(OdometryNoiseModel, OrientationBiasTiltsTheReportedThrustAxisByTheConfiguredAngles)
{
  OdometryNoiseModel model(attitudeErrors(0.0, 0.01, -0.02));
  OdometrySample truth = truthAt(0.0);
  truth.orientation = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ());  // yawed: a body tilt
  model.push(truth, 0.0);
  const OdometrySample out = model.popReady(0.0).front();
  // The body z axis as reported, in the body frame of the truth: rolled and pitched.
  const Eigen::Vector3d z =
      truth.orientation.conjugate() * (out.orientation * Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(z.y(), -std::sin(0.01), 2e-4);  // roll right side down tips z towards -y
  EXPECT_NEAR(z.x(), std::sin(-0.02), 2e-4);  // pitch about +y tips z towards +x
  EXPECT_NEAR(Eigen::AngleAxisd(truth.orientation.conjugate() * out.orientation).angle(),
              std::hypot(0.01, 0.02), 1e-9);
}

TEST(OdometryNoiseModel, AnAttitudeErrorDoesNotTurnTheVelocityInMap)
{
  // A state estimator's velocity comes from its positions: with its attitude off by a bias, it
  // still reports the true map velocity, expressed in its own body frame.
  OdometryNoiseModel::Config config = attitudeErrors(0.01, 0.05, 0.03);
  config.velocity_noise_mps = 0.0;
  OdometryNoiseModel model(config);
  for (int k = 0; k < 100; ++k)
  {
    OdometrySample truth = truthAt(k);
    truth.orientation = Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY());
    truth.linear_velocity_body_mps = Eigen::Vector3d(1.0, -0.5, 0.3);
    model.push(truth, k);
    const OdometrySample out = model.popReady(k).front();
    const Eigen::Vector3d true_map = truth.orientation * truth.linear_velocity_body_mps;
    const Eigen::Vector3d reported_map = out.orientation * out.linear_velocity_body_mps;
    EXPECT_LT((reported_map - true_map).norm(), 1e-9) << "sample " << k;
    // ... while the body-frame twist itself is re-expressed (the rotation is not a no-op).
    EXPECT_GT((out.linear_velocity_body_mps - truth.linear_velocity_body_mps).norm(), 0.03);
  }
}

TEST(OdometryNoiseModel, ConfigValidationNamesTheBadField)
{
  OdometryNoiseModel::Config config;
  EXPECT_EQ(validate(config), "");
  config.latency_s = -0.1;
  EXPECT_NE(validate(config).find("latency_s"), std::string::npos);
  config.latency_s = 0.0;
  config.orientation_bias_pitch_rad = 0.5;
  EXPECT_NE(validate(config).find("orientation_bias_pitch_rad"), std::string::npos);
}

}  // namespace sim
}  // namespace surface_teleop
