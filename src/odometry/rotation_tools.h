// Small rotation and robust-weight helpers shared by the odometry's least-squares steps
// (pose refinement, window adjustment). Internal to src/odometry.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace surface_teleop
{
namespace odometry
{
namespace detail
{
// [v]x: skew(v) * w == v.cross(w).
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v)
{
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// Rotation of the rotation vector theta (axis times angle).
inline Eigen::Matrix3d expSO3(const Eigen::Vector3d& theta)
{
  const double angle = theta.norm();
  if (angle < 1e-12)
    return Eigen::Matrix3d::Identity() + skew(theta);
  return Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
}

// Huber's weight of a residual of norm `error` (1 inside the threshold, threshold / error out).
inline double huberWeight(double error, double threshold)
{
  return error <= threshold ? 1.0 : threshold / error;
}

// Huber's cost scaled to pixels^2: e^2 inside the threshold, 2 k e - k^2 outside.
inline double huberCost(double error, double threshold)
{
  return error <= threshold ? error * error : 2.0 * threshold * error - threshold * threshold;
}
}  // namespace detail
}  // namespace odometry
}  // namespace surface_teleop
