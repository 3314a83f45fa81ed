#include "surface_teleop/control/surface.h"

#include "surface_teleop/control/cylinder_surface.h"
#include "surface_teleop/control/plane_surface.h"
#include "surface_teleop/control/tunnel_surface.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace surface_teleop
{
namespace control
{
namespace
{
// Largest size accepted: a surface kilometres wide is a unit mistake, not an inspection.
constexpr double kMaxSizeM = 1000.0;
constexpr double kUnitTolerance = 1e-3;

bool finite(const Eigen::Vector3d& v)
{
  return v.allFinite();
}

std::string checkSize(const char* name, double value)
{
  std::ostringstream out;
  if (!std::isfinite(value))
    out << name << " is not a finite number";
  else if (value <= 0.0)
    out << name << " must be positive (got " << value << ")";
  else if (value > kMaxSizeM)
    out << name << " is larger than " << kMaxSizeM << " m (got " << value << ")";
  return out.str();
}

std::string checkUnit(const char* name, const Eigen::Vector3d& v)
{
  std::ostringstream out;
  if (!finite(v))
    out << name << " has a non-finite component";
  else if (std::abs(v.norm() - 1.0) > kUnitTolerance)
    out << name << " must be a unit vector (norm " << v.norm() << ")";
  return out.str();
}

}  // namespace

std::string toString(SurfaceType type)
{
  switch (type)
  {
    case SurfaceType::kCylinder:
      return "cylinder";
    case SurfaceType::kPlane:
      return "plane";
    case SurfaceType::kTunnel:
      return "tunnel";
  }
  return "unknown";
}

std::string validate(const SurfaceSpec& spec)
{
  if (!finite(spec.point))
    return "point has a non-finite component";
  if (spec.point.cwiseAbs().maxCoeff() > 1e5)
    return "point is further than 100 km from the map origin";
  std::string reason;
  switch (spec.type)
  {
    case SurfaceType::kCylinder:
      if (!(reason = checkSize("radius", spec.radius_m)).empty())
        return reason;
      return checkSize("height", spec.height_m);
    case SurfaceType::kPlane:
      if (!(reason = checkSize("width1", spec.width1_m)).empty() ||
          !(reason = checkSize("width2", spec.width2_m)).empty() ||
          !(reason = checkUnit("u1", spec.u1)).empty() ||
          !(reason = checkUnit("u2", spec.u2)).empty())
        return reason;
      if (std::abs(spec.u1.dot(spec.u2)) > kUnitTolerance)
      {
        std::ostringstream out;
        out << "u1 and u2 must be orthogonal (u1 . u2 = " << spec.u1.dot(spec.u2) << ")";
        return out.str();
      }
      return "";
    case SurfaceType::kTunnel:
      if (!(reason = checkSize("length", spec.length_m)).empty() ||
          !(reason = checkSize("width_bottom", spec.width_bottom_m)).empty() ||
          !(reason = checkSize("width_top", spec.width_top_m)).empty() ||
          !(reason = checkSize("height", spec.height_m)).empty() ||
          !(reason = checkUnit("u_axis", spec.u_axis)).empty())
        return reason;
      if (std::abs(spec.u_axis.z()) > kUnitTolerance)
        return "u_axis must be horizontal (z component " + std::to_string(spec.u_axis.z()) + ")";
      return "";
  }
  return "unknown surface type " + std::to_string(static_cast<int>(spec.type));
}

SurfacePtr makeSurface(const SurfaceSpec& spec, const SurfaceOptions& options)
{
  const std::string reason = validate(spec);
  if (!reason.empty())
    throw std::invalid_argument("invalid " + toString(spec.type) + " surface: " + reason);
  switch (spec.type)
  {
    case SurfaceType::kCylinder:
      return std::make_shared<CylinderSurface>(spec.point, spec.radius_m, spec.height_m);
    case SurfaceType::kPlane:
      return std::make_shared<PlaneSurface>(spec.point, spec.u1.normalized(), spec.u2.normalized(),
                                            spec.width1_m, spec.width2_m);
    case SurfaceType::kTunnel:
      return std::make_shared<TunnelSurface>(
          spec.point, spec.u_axis.normalized(), spec.length_m, spec.width_bottom_m,
          spec.width_top_m, spec.height_m,
          TunnelSurface::Anticipation{options.tunnel_junction_radius_m, options.anticipation_s,
                                      options.tunnel_switch_hysteresis_m});
  }
  throw std::invalid_argument("unknown surface type");
}

}  // namespace control
}  // namespace surface_teleop
