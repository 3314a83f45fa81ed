// The error-state EKF's pieces: gates, IMU integration, measurement Jacobians, covariance
// health.
#include "surface_teleop/estimation/chi_square.h"
#include "surface_teleop/estimation/error_state_ekf.h"
#include "surface_teleop/estimation/synthetic_flight.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace se = surface_teleop::estimation;
namespace I = se::ErrorIndex;

namespace
{
se::FilterState stateFromTruth(const se::TruthSample& truth)
{
  se::FilterState s;
  s.position_m = truth.position_m;
  s.velocity_mps = truth.velocity_mps;
  s.orientation = truth.orientation;
  s.covariance = 1e-4 * se::ErrorCovariance::Identity();
  return s;
}

// A state moved by the error dx (the filter's convention: local attitude error).
se::FilterState perturbed(const se::FilterState& s, const se::ErrorVector& dx)
{
  se::FilterState p = s;
  p.position_m += dx.segment<3>(I::kPosition);
  p.velocity_mps += dx.segment<3>(I::kVelocity);
  p.orientation = s.orientation * se::quaternionExp(dx.segment<3>(I::kAttitude));
  p.accel_bias_mps2 += dx.segment<3>(I::kAccelBias);
  p.gyro_bias_rad_s += dx.segment<3>(I::kGyroBias);
  p.baro_bias_m += dx(I::kBaroBias);
  p.vo_drift_m += dx.segment<3>(I::kVoDrift);
  return p;
}

// Checks H against central differences of the residual: residual(x + dx) = residual(x) - H dx.
template <int N, typename Model>
void expectJacobianMatchesNumeric(const se::FilterState& s, const Model& model,
                                  double tolerance = 1e-6)
{
  const se::LinearizedMeasurement<N> m = model(s);
  const double h = 1e-6;
  for (int j = 0; j < se::kErrorDim; ++j)
  {
    se::ErrorVector dx = se::ErrorVector::Zero();
    dx(j) = h;
    const Eigen::Matrix<double, N, 1> numeric =
        -(model(perturbed(s, dx)).residual - model(perturbed(s, -dx)).residual) / (2.0 * h);
    for (int i = 0; i < N; ++i)
      EXPECT_NEAR(m.jacobian(i, j), numeric(i), tolerance) << "row " << i << " column " << j;
  }
}
}  // namespace

TEST(ChiSquare, GivenTabulatedQuantilesWhenComputedThenTheyMatch)
{
  EXPECT_NEAR(se::chiSquareQuantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(se::chiSquareQuantile(0.99, 2), 9.210340, 1e-5);
  EXPECT_NEAR(se::chiSquareQuantile(0.999, 3), 16.266236, 1e-5);
  EXPECT_NEAR(se::chiSquareQuantile(0.999, 6), 22.457744, 1e-5);
  EXPECT_NEAR(se::chiSquareQuantile(0.9999, 6), 27.856304, 1e-4);
  EXPECT_NEAR(se::chiSquareCdf(se::chiSquareQuantile(0.5, 4), 4), 0.5, 1e-9);
}

TEST(ErrorStateEkf, GivenNoiseFreeImuWhenDeadReckoningTheManoeuvresThenTheIntegrationIsAccurate)
{
  // Given the exact IMU of the flight at 100 Hz, from the true state at t = 20 s
  const se::SyntheticFlight flight(se::SyntheticFlight::Config{});
  const se::ErrorStateEkf ekf(se::ErrorStateEkf::Config{});
  se::FilterState s = stateFromTruth(flight.at(20.0));
  se::TruthSample previous = flight.at(20.0);
  // When integrating 10 s of circles and accelerations (the sample mid-interval, as the
  // estimator interpolates)
  for (int k = 1; k <= 1000; ++k)
  {
    const se::TruthSample now = flight.at(20.0 + 0.01 * k);
    ekf.propagate(0.5 * (previous.angular_velocity_rad_s + now.angular_velocity_rad_s),
                  0.5 * (previous.specific_force_mps2 + now.specific_force_mps2), 0.01, &s);
    previous = now;
  }
  // Then the kinematics alone drift by millimetres, not centimetres
  const se::TruthSample truth = flight.at(30.0);
  EXPECT_LT((s.position_m - truth.position_m).norm(), 0.005);
  EXPECT_LT((s.velocity_mps - truth.velocity_mps).norm(), 0.002);
  EXPECT_LT(se::quaternionLog(truth.orientation.conjugate() * s.orientation).norm(), 1e-3);
}

TEST(ErrorStateEkf, GivenATiltedStateWhenLinearisingTheMeasurementsThenTheJacobiansAreExact)
{
  se::FilterState s;
  s.position_m = Eigen::Vector3d(0.3, -1.0, 1.7);
  s.orientation = Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(-0.25, Eigen::Vector3d::UnitX());
  s.baro_bias_m = 0.1;
  s.vo_drift_m = Eigen::Vector3d(0.04, -0.03, 0.02);
  const Eigen::Quaterniond measured =
      se::quaternionExp(Eigen::Vector3d(0.01, -0.02, 0.03)) * s.orientation;
  expectJacobianMatchesNumeric<1>(s, [](const se::FilterState& x)
                                  { return se::laserRangeMeasurement(x, 1.9, 0.1, 0.02, 0.01); });
  expectJacobianMatchesNumeric<1>(
      s, [](const se::FilterState& x) { return se::baroHeightMeasurement(x, 1.8, 0.0, 0.05); });
  expectJacobianMatchesNumeric<3>(
      s, [](const se::FilterState& x) { return se::zeroVelocityMeasurement(x, 0.02); });
  expectJacobianMatchesNumeric<2>(
      s, [&measured](const se::FilterState& x) { return se::tiltMeasurement(x, measured, 0.05); });
  Eigen::Matrix<double, 3, 2> directions;
  directions.col(0) = Eigen::Vector3d(0.6, 0.8, 0.0);
  directions.col(1) = Eigen::Vector3d(-0.8, 0.6, 0.0);
  expectJacobianMatchesNumeric<2>(s,
                                  [&directions](const se::FilterState& x)
                                  {
                                    return se::positionFixMeasurement<2>(
                                        x, directions, Eigen::Vector2d(0.5, -0.2),
                                        Eigen::Vector2d(0.01, 0.02));
                                  });
  // The attitude part of the pose residual is Log(q^-1 q_m): its Jacobian is the identity
  // up to terms of the size of the residual (2e-4 rad here).
  const Eigen::Vector3d p_measured = s.position_m + Eigen::Vector3d(0.01, 0.02, -0.01);
  const Eigen::Quaterniond q_measured =
      s.orientation * se::quaternionExp(Eigen::Vector3d(1e-4, -2e-4, 1e-4));
  expectJacobianMatchesNumeric<6>(
      s,
      [&](const se::FilterState& x)
      { return se::poseMeasurement(x, p_measured, q_measured, 1e-4 * se::Matrix6d::Identity()); },
      3e-4);
}

TEST(ErrorStateEkf, GivenAPoseUpdateWhenFusedThenTheStateMovesTowardsItAndTheCovarianceShrinks)
{
  const se::ErrorStateEkf ekf(se::ErrorStateEkf::Config{});
  se::FilterState s;
  s.covariance = 0.01 * se::ErrorCovariance::Identity();  // 10 cm, 0.1 rad
  // A VO without drift (vo_drift_random_walk_m_sqrt_s 0): its pose is absolute.
  s.covariance.middleRows<3>(I::kVoDrift).setZero();
  s.covariance.middleCols<3>(I::kVoDrift).setZero();
  const Eigen::Vector3d measured(0.1, 0.0, 0.0);
  const se::UpdateOutcome outcome =
      ekf.update(se::poseMeasurement(s, measured, Eigen::Quaterniond::Identity(),
                                     0.01 * se::Matrix6d::Identity()),
                 se::chiSquareQuantile(0.999, 6), &s);
  ASSERT_TRUE(outcome.accepted);
  // Equal prior and measurement variances: half-way, half the variance.
  EXPECT_NEAR(s.position_m.x(), 0.05, 1e-9);
  EXPECT_NEAR(s.covariance(0, 0), 0.005, 1e-9);
  EXPECT_NEAR(outcome.mahalanobis_squared, 0.1 * 0.1 / 0.02, 1e-9);
}

TEST(ErrorStateEkf, GivenADriftingVoWhenAPositionFixDisagreesThenTheDriftTakesTheDifference)
{
  se::ErrorStateEkf::Config config;
  config.vo_drift_random_walk_m_sqrt_s = 0.01;
  const se::ErrorStateEkf ekf(config);
  se::FilterState s;
  s.covariance = 1e-6 * se::ErrorCovariance::Identity();
  // Given 60 s of propagation at rest: the drift's variance grows as the random walk's.
  const Eigen::Vector3d at_rest(0.0, 0.0, config.gravity_mps2);
  for (int k = 0; k < 6000; ++k)
    ekf.propagate(Eigen::Vector3d::Zero(), at_rest, 0.01, &s);
  EXPECT_NEAR(s.covariance(I::kVoDrift, I::kVoDrift), 1e-6 + 0.01 * 0.01 * 60.0, 1e-6);
  // When the VO says x = 8 cm while a fix against the structure says x = 0
  for (int k = 0; k < 20; ++k)
  {
    ASSERT_TRUE(ekf.update(se::poseMeasurement(s, Eigen::Vector3d(0.08, 0.0, 0.0),
                                               Eigen::Quaterniond::Identity(),
                                               1e-4 * se::Matrix6d::Identity()),
                           0.0, &s)
                    .accepted);
    ASSERT_TRUE(ekf.update(se::positionFixMeasurement<1>(s, Eigen::Vector3d::UnitX(),
                                                         Eigen::Matrix<double, 1, 1>(0.0),
                                                         Eigen::Matrix<double, 1, 1>(0.01)),
                           0.0, &s)
                    .accepted);
  }
  // Then the position follows the fix and the VO's disagreement is its drift.
  EXPECT_NEAR(s.position_m.x(), 0.0, 0.005);
  EXPECT_NEAR(s.vo_drift_m.x(), 0.08, 0.005);
  EXPECT_NEAR(s.position_m.x() + s.vo_drift_m.x(), 0.08, 0.003);
  // A re-anchored VO starts again without drift.
  se::resetVoDrift(&s);
  EXPECT_EQ(s.vo_drift_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.covariance.middleRows<3>(I::kVoDrift).norm(), 0.0);
}

TEST(ErrorStateEkf, GivenALongRunOfPropagationsAndUpdatesThenTheCovarianceStaysSymmetricPositive)
{
  const se::SyntheticFlight flight(se::SyntheticFlight::Config{});
  const se::ErrorStateEkf ekf(se::ErrorStateEkf::Config{});
  se::FilterState s = stateFromTruth(flight.at(5.0));
  for (int k = 1; k <= 3000; ++k)
  {
    const se::TruthSample truth = flight.at(5.0 + 0.01 * k);
    ekf.propagate(truth.angular_velocity_rad_s, truth.specific_force_mps2, 0.01, &s);
    if (k % 5 == 0)
      ekf.update(se::poseMeasurement(s, truth.position_m, truth.orientation,
                                     1e-4 * se::Matrix6d::Identity()),
                 0.0, &s);
    if (k % 2 == 0)
      ekf.update(se::laserRangeMeasurement(s, truth.position_m.z(), 0.0, 0.0, 0.01), 0.0, &s);
  }
  EXPECT_LT((s.covariance - s.covariance.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::SelfAdjointEigenSolver<se::ErrorCovariance> eigen(s.covariance);
  EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
}
