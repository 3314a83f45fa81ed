#include "surface_teleop/odometry/pose_refinement.h"

#include "rotation_tools.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace surface_teleop
{
namespace odometry
{
using detail::expSO3;
using detail::huberCost;
using detail::huberWeight;
using detail::skew;

double reprojectionError(const Eigen::Vector3d& p_M, const Eigen::Vector2d& pixel,
                         const vision::StereoCameraConfig& camera, const Eigen::Isometry3d& T_C_M)
{
  const Eigen::Vector3d p_C = T_C_M * p_M;
  if (p_C.z() <= 1e-6)
    return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d projected(camera.fx_px * p_C.x() / p_C.z() + camera.cx_px,
                                  camera.fy_px * p_C.y() / p_C.z() + camera.cy_px);
  return (projected - pixel).norm();
}

PoseRefinementResult refinePose(const std::vector<Eigen::Vector3d>& points_M,
                                const std::vector<Eigen::Vector2d>& pixels,
                                const vision::StereoCameraConfig& camera,
                                const Eigen::Isometry3d& T_B_C,
                                const Eigen::Isometry3d& T_M_B_initial,
                                const PoseRefinementConfig& config)
{
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  PoseRefinementResult result;
  result.T_M_B = T_M_B_initial;
  const size_t n = points_M.size();
  if (n < 4 || pixels.size() != n)
    return result;

  const Eigen::Isometry3d T_C_B = T_B_C.inverse();
  const Eigen::Matrix3d R_C_B = T_C_B.rotation();
  Eigen::Matrix3d R = T_M_B_initial.rotation();
  Eigen::Vector3d p = T_M_B_initial.translation();
  Matrix6d H = Matrix6d::Zero();
  double weighted_sq = 0.0;

  // One pass more than iterations: the last one only evaluates H and the residual at the
  // final pose, which the covariance needs.
  for (int it = 0; it <= config.iterations; ++it)
  {
    H.setZero();
    Vector6d g = Vector6d::Zero();
    weighted_sq = 0.0;
    const Eigen::Matrix3d R_C_M = R_C_B * R.transpose();
    int used = 0;
    for (size_t i = 0; i < n; ++i)
    {
      const Eigen::Vector3d d_M = points_M[i] - p;
      const Eigen::Vector3d p_C = R_C_M * d_M + T_C_B.translation();
      if (p_C.z() <= 1e-3)
        continue;
      const double iz = 1.0 / p_C.z();
      const Eigen::Vector2d r(camera.fx_px * p_C.x() * iz + camera.cx_px - pixels[i].x(),
                              camera.fy_px * p_C.y() * iz + camera.cy_px - pixels[i].y());
      const double e = r.norm();
      const double w = huberWeight(e, config.huber_threshold_px);
      Eigen::Matrix<double, 2, 3> J_proj;
      J_proj << camera.fx_px * iz, 0.0, -camera.fx_px * p_C.x() * iz * iz, 0.0, camera.fy_px * iz,
          -camera.fy_px * p_C.y() * iz * iz;
      // p_C = R_C_B R^T (p_M - p) + t_C_B; with p' = p + dp and R' = Exp(theta) R:
      // d p_C / d p = -R_C_M, d p_C / d theta = R_C_M [p_M - p]x.
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = -J_proj * R_C_M;
      J.rightCols<3>() = J_proj * R_C_M * skew(d_M);
      H.noalias() += w * J.transpose() * J;
      g.noalias() += w * J.transpose() * r;
      weighted_sq += huberCost(e, config.huber_threshold_px);
      ++used;
    }
    if (used < 4)
      return result;
    result.iterations = it;
    if (it == config.iterations)
      break;
    const Eigen::LDLT<Matrix6d> ldlt(H);
    if (ldlt.info() != Eigen::Success)
      return result;
    const Vector6d delta = -ldlt.solve(g);
    if (!delta.allFinite())
      return result;
    p += delta.head<3>();
    R = expSO3(delta.tail<3>()) * R;
    if (delta.norm() < config.convergence_step)
    {
      // Converged: one more pass evaluates H at the new pose.
      it = config.iterations - 1;
    }
  }

  const Eigen::FullPivLU<Matrix6d> lu(H);
  if (!lu.isInvertible())
    return result;
  // Two residuals per point, six parameters.
  int dof = 2 * static_cast<int>(n) - 6;
  const double sigma2 = std::max(weighted_sq / std::max(dof, 1),
                                 config.min_pixel_sigma_px * config.min_pixel_sigma_px);
  Eigen::Quaterniond q(R);
  q.normalize();
  result.T_M_B.linear() = q.toRotationMatrix();
  result.T_M_B.translation() = p;
  result.covariance = sigma2 * lu.inverse();
  result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
  result.sigma_px = std::sqrt(sigma2);
  result.valid = true;
  return result;
}

}  // namespace odometry
}  // namespace surface_teleop
