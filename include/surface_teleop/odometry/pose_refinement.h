// Gauss-Newton refinement of a pose on 2D-3D matches (eVO's final "pose refinement" step
// after P3P + RANSAC): minimises the Huber-weighted reprojection error of map points in the
// left image over the pose of base_link in map, and gives the fit's covariance.
// Plain functions, thread-safe.
#pragma once

#include "surface_teleop/vision/stereo_camera.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace surface_teleop
{
namespace odometry
{
struct PoseRefinementConfig
{
  int iterations = 10;
  double huber_threshold_px = 1.0;
  // The residual's scale never goes below it (a perfect fit is not a perfect pose).
  double min_pixel_sigma_px = 0.3;
  // Stop when the update is smaller than this (metres and radians).
  double convergence_step = 1e-7;
};

struct PoseRefinementResult
{
  Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
  // Of (p_x, p_y, p_z, theta_x, theta_y, theta_z): position of base_link in map and a small
  // rotation of map applied on the left (R' = Exp(theta) R): REP-103's x y z rotx roty rotz.
  // sigma^2 (J^T W J)^-1, sigma the robust RMS reprojection error.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  double sigma_px = 0.0;
  int iterations = 0;
  bool valid = false;  // false: fewer than 4 usable points or a singular normal matrix
};

// Refines T_M_B from `T_M_B_initial` on the points p_M (map) seen at `pixels` by the left
// camera at T_B_C.
PoseRefinementResult refinePose(const std::vector<Eigen::Vector3d>& points_M,
                                const std::vector<Eigen::Vector2d>& pixels,
                                const vision::StereoCameraConfig& camera,
                                const Eigen::Isometry3d& T_B_C,
                                const Eigen::Isometry3d& T_M_B_initial,
                                const PoseRefinementConfig& config = PoseRefinementConfig());

// Reprojection error (pixels) of p_M seen from the left camera at T_M_C; +inf behind it.
double reprojectionError(const Eigen::Vector3d& p_M, const Eigen::Vector2d& pixel,
                         const vision::StereoCameraConfig& camera, const Eigen::Isometry3d& T_C_M);

}  // namespace odometry
}  // namespace surface_teleop
