#include "surface_teleop/odometry/trajectory.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace surface_teleop
{
namespace odometry
{
bool Trajectory::append(double stamp_s, const Eigen::Isometry3d& T_M_B)
{
  if (!poses_.empty() && stamp_s <= poses_.back().stamp_s)
    return false;
  poses_.push_back(StampedPose{stamp_s, T_M_B});
  return true;
}

void Trajectory::dropBefore(double stamp_s)
{
  while (poses_.size() > 1 && poses_[1].stamp_s <= stamp_s)
    poses_.pop_front();
}

bool Trajectory::interpolate(double stamp_s, Eigen::Isometry3d* T_M_B) const
{
  if (poses_.empty() || stamp_s < poses_.front().stamp_s || stamp_s > poses_.back().stamp_s)
    return false;
  const auto after = std::lower_bound(poses_.begin(), poses_.end(), stamp_s,
                                      [](const StampedPose& p, double t) { return p.stamp_s < t; });
  if (after->stamp_s == stamp_s || after == poses_.begin())
  {
    *T_M_B = after->T_M_B;
    return true;
  }
  const StampedPose& a = *(after - 1);
  const StampedPose& b = *after;
  const double s = (stamp_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
  const Eigen::Quaterniond qa(a.T_M_B.rotation()), qb(b.T_M_B.rotation());
  T_M_B->setIdentity();
  T_M_B->linear() = qa.slerp(s, qb).toRotationMatrix();
  T_M_B->translation() = (1.0 - s) * a.T_M_B.translation() + s * b.T_M_B.translation();
  return true;
}

double Trajectory::length_m() const
{
  double length = 0.0;
  for (size_t i = 1; i < poses_.size(); ++i)
    length += (poses_[i].T_M_B.translation() - poses_[i - 1].T_M_B.translation()).norm();
  return length;
}

Trajectory Trajectory::loadTum(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw TrajectoryError("cannot read " + path);
  Trajectory trajectory;
  std::string line;
  int number = 0;
  while (std::getline(in, line))
  {
    ++number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#')
      continue;
    std::istringstream fields(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(fields >> t >> x >> y >> z >> qx >> qy >> qz >> qw))
      throw TrajectoryError(path + ":" + std::to_string(number) +
                            ": expected 't x y z qx qy qz qw'");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (!(q.norm() > 0.5))
      throw TrajectoryError(path + ":" + std::to_string(number) + ": not a unit quaternion");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    if (!trajectory.append(t, T))
      throw TrajectoryError(path + ":" + std::to_string(number) + ": stamps must increase");
  }
  return trajectory;
}

void Trajectory::saveTum(const std::string& path) const
{
  std::ofstream out(path);
  if (!out)
    throw TrajectoryError("cannot write " + path);
  out << std::fixed;
  for (const StampedPose& p : poses_)
  {
    const Eigen::Quaterniond q(p.T_M_B.rotation());
    const Eigen::Vector3d& t = p.T_M_B.translation();
    out << std::setprecision(6) << p.stamp_s << ' ' << std::setprecision(6) << t.x() << ' ' << t.y()
        << ' ' << t.z() << ' ' << std::setprecision(9) << q.x() << ' ' << q.y() << ' ' << q.z()
        << ' ' << q.w() << '\n';
  }
  if (!out)
    throw TrajectoryError("cannot write " + path);
}

TrajectoryErrors compare(const Trajectory& ground_truth, const Trajectory& estimate)
{
  TrajectoryErrors e;
  double sum_sq = 0.0;
  double first_s = 0.0, last_s = 0.0;
  Eigen::Isometry3d last_gt = Eigen::Isometry3d::Identity(),
                    last_est = Eigen::Isometry3d::Identity();
  for (const StampedPose& p : estimate.poses())
  {
    Eigen::Isometry3d gt;
    if (!ground_truth.interpolate(p.stamp_s, &gt))
      continue;
    const double error = (p.T_M_B.translation() - gt.translation()).norm();
    const double rotation_error =
        Eigen::AngleAxisd(gt.rotation().transpose() * p.T_M_B.rotation()).angle() * 180.0 / M_PI;
    if (e.matched == 0)
      first_s = p.stamp_s;
    last_s = p.stamp_s;
    last_gt = gt;
    last_est = p.T_M_B;
    sum_sq += error * error;
    e.max_error_m = std::max(e.max_error_m, error);
    e.max_rotation_error_deg = std::max(e.max_rotation_error_deg, rotation_error);
    ++e.matched;
  }
  if (e.matched == 0)
    return e;
  e.duration_s = last_s - first_s;
  Eigen::Vector3d previous;
  bool has_previous = false;
  for (const StampedPose& p : ground_truth.poses())
  {
    if (p.stamp_s < first_s || p.stamp_s > last_s)
      continue;
    if (has_previous)
      e.distance_m += (p.T_M_B.translation() - previous).norm();
    previous = p.T_M_B.translation();
    has_previous = true;
  }
  e.ate_rmse_m = std::sqrt(sum_sq / e.matched);
  e.end_error_m = (last_est.translation() - last_gt.translation()).norm();
  e.end_drift_percent = e.distance_m > 0.0 ? 100.0 * e.end_error_m / e.distance_m : 0.0;
  e.end_rotation_error_deg =
      Eigen::AngleAxisd(last_gt.rotation().transpose() * last_est.rotation()).angle() * 180.0 /
      M_PI;
  e.rotation_drift_deg_per_min =
      e.duration_s > 0.0 ? e.end_rotation_error_deg / (e.duration_s / 60.0) : 0.0;
  return e;
}

}  // namespace odometry
}  // namespace surface_teleop
