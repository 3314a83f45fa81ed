#include "surface_teleop/control/cylinder_surface.h"

#include <cmath>
#include <stdexcept>

namespace surface_teleop
{
namespace control
{
namespace
{
constexpr int kCircleSegments = 72;
constexpr int kGeneratrices = 8;
}  // namespace

CylinderSurface::CylinderSurface(const Eigen::Vector3d& axis_point, double radius_m,
                                 double height_m)
  : axis_point_(axis_point), radius_m_(radius_m), height_m_(height_m)
{
  if (!(radius_m > 0.0) || !(height_m > 0.0) || !axis_point.allFinite())
    throw std::invalid_argument("cylinder needs a finite axis point and positive radius, height");
}

SurfaceFrame CylinderSurface::frameAt(const Eigen::Vector3d& xi) const
{
  const Eigen::Vector2d radial = (xi - axis_point_).head<2>();
  const double rho = radial.norm();
  const Eigen::Vector2d e_r = rho > 1e-9 ? Eigen::Vector2d(radial / rho) : Eigen::Vector2d::UnitX();
  SurfaceFrame frame;
  frame.e1 = Eigen::Vector3d(e_r.x(), e_r.y(), 0.0);   // e_r
  frame.e2 = Eigen::Vector3d(-e_r.y(), e_r.x(), 0.0);  // e_theta
  frame.e3 = Eigen::Vector3d::UnitZ();                 // e_h
  return frame;
}

Projection CylinderSurface::project(const Eigen::Vector3d& xi, int /*previous_subplane*/) const
{
  Projection p;
  p.frame = frameAt(xi);
  const double xi_h = xi.z() - axis_point_.z();
  // eq. (1): radial component r, height saturated to [0, h]; in the rotating frame xi_theta = 0.
  p.xi_des = axis_point_ + radius_m_ * p.frame.e1 + saturate(xi_h, 0.0, height_m_) * p.frame.e3;
  // The two outer edges, eq. (13): the bottom and top circles, normal along e_h.
  p.edges.push_back({"bottom", xi_h, Eigen::Vector2d(0.0, -1.0)});
  p.edges.push_back({"top", height_m_ - xi_h, Eigen::Vector2d(0.0, 1.0)});
  return p;
}

double CylinderSurface::distance(const Eigen::Vector3d& xi) const
{
  const double rho = (xi - axis_point_).head<2>().norm();
  const double xi_h = xi.z() - axis_point_.z();
  const double above = std::max({0.0, -xi_h, xi_h - height_m_});
  return std::hypot(rho - radius_m_, above);
}

double CylinderSurface::boundsExcess(const Eigen::Vector3d& xi) const
{
  const double xi_h = xi.z() - axis_point_.z();
  return std::max({0.0, -xi_h, xi_h - height_m_});
}

bool CylinderSurface::automaticYaw(const Eigen::Vector3d& /*xi*/, const Projection& projection,
                                   double* yaw_rad) const
{
  // Towards the axis: along -e_r.
  *yaw_rad = std::atan2(-projection.frame.e1.y(), -projection.frame.e1.x());
  return true;
}

double CylinderSurface::automaticYawRate(const Projection& projection,
                                         const Eigen::Vector3d& v) const
{
  // Facing the axis, the heading turns with the angular position: d(theta)/dt = v_theta / r.
  return v.dot(projection.frame.e2) / radius_m_;
}

Eigen::Vector3d CylinderSurface::curvatureAcceleration(const Projection& projection,
                                                       const Eigen::Vector3d& v) const
{
  const double v_theta = v.dot(projection.frame.e2);
  return -(v_theta * v_theta / radius_m_) * projection.frame.e1;
}

std::vector<EdgeSegment> CylinderSurface::outline() const
{
  std::vector<EdgeSegment> segments;
  auto on_circle = [this](double angle, double h)
  {
    return Eigen::Vector3d(axis_point_.x() + radius_m_ * std::cos(angle),
                           axis_point_.y() + radius_m_ * std::sin(angle), axis_point_.z() + h);
  };
  for (int i = 0; i < kCircleSegments; ++i)
  {
    const double a0 = 2.0 * M_PI * i / kCircleSegments;
    const double a1 = 2.0 * M_PI * (i + 1) / kCircleSegments;
    segments.push_back({"bottom", on_circle(a0, 0.0), on_circle(a1, 0.0), true});
    segments.push_back({"top", on_circle(a0, height_m_), on_circle(a1, height_m_), true});
  }
  for (int i = 0; i < kGeneratrices; ++i)
  {
    const double a = 2.0 * M_PI * i / kGeneratrices;
    segments.push_back({"generatrix", on_circle(a, 0.0), on_circle(a, height_m_), false});
  }
  return segments;
}

}  // namespace control
}  // namespace surface_teleop
