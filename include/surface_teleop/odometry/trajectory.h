// Stamped poses of base_link in map: TUM files (`t x y z qx qy qz qw`, the format of the TUM
// RGB-D benchmark and of the evo tool), interpolation, and the errors of an estimate against
// a ground truth. Not thread-safe (plain value type).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <deque>
#include <stdexcept>
#include <string>

namespace surface_teleop
{
namespace odometry
{
// Thrown by the TUM reader/writer; what() names the file (and line).
class TrajectoryError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

struct StampedPose
{
  double stamp_s = 0.0;
  Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
};

class Trajectory
{
public:
  // Poses must come in strictly increasing stamps; an older one is ignored (returns false).
  bool append(double stamp_s, const Eigen::Isometry3d& T_M_B);
  // Forgets the poses older than stamp_s, keeping one before it so interpolation still works.
  void dropBefore(double stamp_s);
  // Linear in position, slerp in rotation between the two poses around stamp_s; false
  // outside [front, back].
  bool interpolate(double stamp_s, Eigen::Isometry3d* T_M_B) const;

  const std::deque<StampedPose>& poses() const
  {
    return poses_;
  }
  bool empty() const
  {
    return poses_.empty();
  }
  size_t size() const
  {
    return poses_.size();
  }
  // Sum of the distances between consecutive positions.
  double length_m() const;

  static Trajectory loadTum(const std::string& path);
  void saveTum(const std::string& path) const;

private:
  std::deque<StampedPose> poses_;
};

// Errors of `estimate` against `ground_truth` (interpolated at the estimate's stamps), without
// any alignment: both start from the same known pose.
struct TrajectoryErrors
{
  size_t matched = 0;
  double duration_s = 0.0;  // first to last matched stamp
  double distance_m = 0.0;  // ground truth's path length over that span
  double ate_rmse_m = 0.0;  // absolute trajectory error, position, RMS
  double max_error_m = 0.0;
  double end_error_m = 0.0;        // at the last matched pose
  double end_drift_percent = 0.0;  // end_error_m / distance_m
  double end_rotation_error_deg = 0.0;
  double rotation_drift_deg_per_min = 0.0;  // end rotation error / duration
  double max_rotation_error_deg = 0.0;
};
TrajectoryErrors compare(const Trajectory& ground_truth, const Trajectory& estimate);

}  // namespace odometry
}  // namespace surface_teleop
