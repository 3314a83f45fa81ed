// Cylinder C (paper Section II, eqs. (1)-(3)): vertical axis through `point`, radius r,
// height h above `point`. Frame (P; e_r, e_theta, e_h).
#pragma once

#include "surface_teleop/control/surface.h"

namespace surface_teleop
{
namespace control
{
class CylinderSurface : public Surface
{
public:
  // Throws std::invalid_argument on a non-positive radius or height.
  CylinderSurface(const Eigen::Vector3d& axis_point, double radius_m, double height_m);

  SurfaceType type() const override
  {
    return SurfaceType::kCylinder;
  }
  Projection project(const Eigen::Vector3d& xi, int previous_subplane = -1) const override;
  double distance(const Eigen::Vector3d& xi) const override;
  double boundsExcess(const Eigen::Vector3d& xi) const override;
  bool automaticYaw(const Eigen::Vector3d& xi, const Projection& projection,
                    double* yaw_rad) const override;
  std::vector<EdgeSegment> outline() const override;
  // -(v . e_theta)^2 / r e_r: going round at speed v_theta needs v_theta^2 / r towards the axis.
  double automaticYawRate(const Projection& projection, const Eigen::Vector3d& v) const override;
  Eigen::Vector3d curvatureAcceleration(const Projection& projection,
                                        const Eigen::Vector3d& v) const override;

  const Eigen::Vector3d& axisPoint() const
  {
    return axis_point_;
  }
  double radius() const
  {
    return radius_m_;
  }
  double height() const
  {
    return height_m_;
  }

private:
  // Cylindrical frame at xi; on the axis itself e_r is undefined and e_x is used.
  SurfaceFrame frameAt(const Eigen::Vector3d& xi) const;

  Eigen::Vector3d axis_point_;
  double radius_m_;
  double height_m_;
};

}  // namespace control
}  // namespace surface_teleop
