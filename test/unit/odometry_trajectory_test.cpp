// Trajectories of base_link in map: TUM files read back what was written (as evo reads them),
// interpolation between stamps, and the no-alignment errors the VO benchmark reports.
#include "surface_teleop/odometry/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace surface_teleop
{
namespace odometry
{
namespace
{
Eigen::Isometry3d pose(double x, double y, double yaw)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 1.0);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}
}  // namespace

TEST(TrajectoryTest, TumFileReadsBackWhatWasWritten)
{
  Trajectory written;
  for (int i = 0; i < 10; ++i)
    written.append(0.05 * i, pose(0.1 * i, -0.2 * i, 0.3 * i));
  const std::string path = ::testing::TempDir() + "/trajectory_test.tum";
  written.saveTum(path);
  const Trajectory read = Trajectory::loadTum(path);
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i)
  {
    EXPECT_NEAR(read.poses()[i].stamp_s, written.poses()[i].stamp_s, 1e-6);
    EXPECT_TRUE(read.poses()[i].T_M_B.isApprox(written.poses()[i].T_M_B, 1e-6));
  }
  std::remove(path.c_str());
}

TEST(TrajectoryTest, MalformedLinesAreRefusedWithTheirNumber)
{
  const std::string path = ::testing::TempDir() + "/trajectory_bad.tum";
  std::ofstream(path) << "# comment\n0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0\n";
  try
  {
    Trajectory::loadTum(path);
    FAIL() << "no error";
  }
  catch (const TrajectoryError& e)
  {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(TrajectoryTest, InterpolatesPositionAndRotationBetweenStamps)
{
  Trajectory trajectory;
  trajectory.append(1.0, pose(0.0, 0.0, 0.0));
  trajectory.append(2.0, pose(2.0, 4.0, 1.0));
  Eigen::Isometry3d T;
  ASSERT_TRUE(trajectory.interpolate(1.25, &T));
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.5, 1.0, 1.0)));
  EXPECT_NEAR(Eigen::AngleAxisd(T.rotation()).angle(), 0.25, 1e-9);
  EXPECT_FALSE(trajectory.interpolate(0.99, &T));
  EXPECT_FALSE(trajectory.interpolate(2.01, &T));
  // Keeping a second of history leaves what the last stamps need.
  trajectory.append(3.0, pose(3.0, 4.0, 1.0));
  trajectory.dropBefore(2.5);
  EXPECT_TRUE(trajectory.interpolate(2.5, &T));
  EXPECT_EQ(trajectory.size(), 2u);
}

TEST(TrajectoryTest, ErrorsAreAbsoluteWithoutAlignment)
{
  // Given a 10 m straight flight and an estimate 10 cm to the side at the end, 1 deg off
  Trajectory truth, estimate;
  for (int i = 0; i <= 100; ++i)
  {
    truth.append(0.6 * i, pose(0.1 * i, 0.0, 0.0));
    estimate.append(0.6 * i, pose(0.1 * i, 0.001 * i, i * M_PI / 180.0 / 100.0));
  }
  const TrajectoryErrors e = compare(truth, estimate);
  EXPECT_EQ(e.matched, 101u);
  EXPECT_NEAR(e.distance_m, 10.0, 1e-9);
  EXPECT_NEAR(e.end_error_m, 0.1, 1e-9);
  EXPECT_NEAR(e.end_drift_percent, 1.0, 1e-9);
  EXPECT_NEAR(e.max_error_m, 0.1, 1e-9);
  EXPECT_NEAR(e.rotation_drift_deg_per_min, 1.0, 1e-6);  // 1 deg over 60 s
  EXPECT_NEAR(e.ate_rmse_m, std::sqrt(0.000001 * 100 * 101 * 201 / 6 / 101), 1e-9);
}

}  // namespace odometry
}  // namespace surface_teleop
