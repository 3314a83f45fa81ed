#include "surface_teleop/evaluation/reference_surface.h"

#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace surface_teleop
{
namespace evaluation
{
namespace
{
constexpr double kUnitTolerance = 1e-3;
constexpr int kCircleSegments = 72;
constexpr int kGeneratrices = 8;

// The keys each type takes besides `type` (doc/surfaces.md).
const std::map<std::string, std::set<std::string>>& keysByType()
{
  static const std::map<std::string, std::set<std::string>> keys = {
      {"cylinder", {"point", "radius", "height"}},
      {"plane", {"point", "u1", "u2", "width1", "width2"}},
      {"tunnel", {"point", "u_axis", "length", "width_bottom", "width_top", "height"}}};
  return keys;
}

[[noreturn]] void fail(const std::string& key, const std::string& why)
{
  throw std::invalid_argument("surface/" + key + ": " + why);
}

double number(const YAML::Node& map, const std::string& key)
{
  const YAML::Node node = map[key];
  if (!node)
    fail(key, "missing");
  double value = 0.0;
  try
  {
    value = node.as<double>();
  }
  catch (const YAML::Exception&)
  {
    fail(key, "is not a number");
  }
  if (!std::isfinite(value))
    fail(key, "is not finite");
  return value;
}

double size(const YAML::Node& map, const std::string& key)
{
  const double value = number(map, key);
  if (!(value > 0.0))
    fail(key, "must be positive");
  return value;
}

Eigen::Vector3d vector3(const YAML::Node& map, const std::string& key)
{
  const YAML::Node node = map[key];
  if (!node)
    fail(key, "missing");
  if (!node.IsSequence() || node.size() != 3)
    fail(key, "must be a list of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
  {
    try
    {
      v[i] = node[i].as<double>();
    }
    catch (const YAML::Exception&)
    {
      fail(key, "must be a list of 3 numbers");
    }
  }
  if (!v.allFinite())
    fail(key, "has a non-finite component");
  return v;
}

Eigen::Vector3d unit(const YAML::Node& map, const std::string& key)
{
  const Eigen::Vector3d v = vector3(map, key);
  if (std::abs(v.norm() - 1.0) > kUnitTolerance)
    fail(key, "must be a unit vector");
  return v.normalized();
}

double clamp(double x, double lo, double hi)
{
  return std::min(std::max(x, lo), hi);
}

// How far x lies outside [-half, half].
double outside(double x, double half)
{
  return std::max(std::abs(x) - half, 0.0);
}

}  // namespace

SurfaceDescription parseSurfaceYaml(const std::string& text)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument(std::string("not YAML: ") + e.what());
  }
  const YAML::Node surface = root.IsMap() ? root["surface"] : YAML::Node();
  if (!surface || !surface.IsMap())
    throw std::invalid_argument("no `surface:` map");
  SurfaceDescription d;
  if (!surface["type"] || !surface["type"].IsScalar())
    fail("type", "missing");
  d.type = surface["type"].as<std::string>();
  const auto keys = keysByType().find(d.type);
  if (keys == keysByType().end())
    fail("type", "unknown type '" + d.type + "' (cylinder, plane, tunnel)");
  for (const auto& entry : surface)
  {
    const std::string key = entry.first.as<std::string>();
    if (key != "type" && !keys->second.count(key))
      fail(key, "is not a key of a " + d.type);
  }
  d.point = vector3(surface, "point");
  if (d.type == "cylinder")
  {
    d.radius_m = size(surface, "radius");
    d.height_m = size(surface, "height");
  }
  else if (d.type == "plane")
  {
    d.u1 = unit(surface, "u1");
    d.u2 = unit(surface, "u2");
    if (std::abs(d.u1.dot(d.u2)) > kUnitTolerance)
      fail("u2", "must be orthogonal to u1");
    d.width1_m = size(surface, "width1");
    d.width2_m = size(surface, "width2");
  }
  else
  {
    d.u_axis = unit(surface, "u_axis");
    if (std::abs(d.u_axis.z()) > kUnitTolerance)
      fail("u_axis", "must be horizontal");
    d.length_m = size(surface, "length");
    d.width_bottom_m = size(surface, "width_bottom");
    d.width_top_m = size(surface, "width_top");
    d.height_m = size(surface, "height");
  }
  return d;
}

SurfaceDescription loadSurfaceFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::invalid_argument("cannot read surface file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  try
  {
    return parseSurfaceYaml(text.str());
  }
  catch (const std::invalid_argument& e)
  {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

ReferenceSurface::ReferenceSurface(const SurfaceDescription& description)
  : description_(description)
{
  if (!keysByType().count(description.type))
    throw std::invalid_argument("unknown surface type '" + description.type + "'");
  if (description.type == "plane")
    normal_ = description.u1.cross(description.u2).normalized();
  if (description.type == "tunnel")
  {
    const Eigen::Vector3d axis(description.u_axis.x(), description.u_axis.y(), 0.0);
    lateral_ = Eigen::Vector3d(-axis.y(), axis.x(), 0.0).normalized();  // z ^ axis
    const double wb = 0.5 * description.width_bottom_m;
    const double wt = 0.5 * description.width_top_m;
    const double h = description.height_m;
    section_ = {{{Eigen::Vector2d(-wb, 0.0), Eigen::Vector2d(-wt, h)},
                 {Eigen::Vector2d(-wt, h), Eigen::Vector2d(wt, h)},
                 {Eigen::Vector2d(wt, h), Eigen::Vector2d(wb, 0.0)}}};
  }
}

Eigen::Vector3d ReferenceSurface::tunnelFrame(const Eigen::Vector3d& p) const
{
  const Eigen::Vector3d rel = p - description_.point;
  if (description_.type != "tunnel")
    return rel;
  return Eigen::Vector3d(rel.dot(description_.u_axis.normalized()), rel.dot(lateral_), rel.z());
}

double ReferenceSurface::patchDistance(int i, const Eigen::Vector3d& p,
                                       double* segment_parameter) const
{
  const Eigen::Vector3d local = tunnelFrame(p);
  const Eigen::Vector2d q(local.y(), local.z());
  const SectionSegment& s = section_[i];
  const Eigen::Vector2d ab = s.b - s.a;
  const double t = (q - s.a).dot(ab) / ab.squaredNorm();
  *segment_parameter = t;
  const double in_section = (q - (s.a + clamp(t, 0.0, 1.0) * ab)).norm();
  return std::hypot(in_section, outside(local.x(), 0.5 * description_.length_m));
}

double ReferenceSurface::distance(const Eigen::Vector3d& p) const
{
  const SurfaceDescription& d = description_;
  const Eigen::Vector3d rel = p - d.point;
  if (d.type == "cylinder")
  {
    const double radial = std::hypot(rel.x(), rel.y()) - d.radius_m;
    const double vertical = rel.z() < 0.0 ? -rel.z() : std::max(rel.z() - d.height_m, 0.0);
    return std::hypot(radial, vertical);
  }
  if (d.type == "plane")
  {
    const double a = outside(rel.dot(d.u1), 0.5 * d.width1_m);
    const double b = outside(rel.dot(d.u2), 0.5 * d.width2_m);
    return std::sqrt(a * a + b * b + std::pow(rel.dot(normal_), 2));
  }
  double t = 0.0;
  return patchDistance(nearestPatch(p), p, &t);
}

int ReferenceSurface::nearestPatch(const Eigen::Vector3d& p) const
{
  if (description_.type != "tunnel")
    return -1;
  int best = 0;
  double best_distance = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    double t = 0.0;
    const double d = patchDistance(i, p, &t);
    if (i == 0 || d < best_distance)
    {
      best = i;
      best_distance = d;
    }
  }
  return best;
}

double ReferenceSurface::boundsExcess(const Eigen::Vector3d& p) const
{
  const SurfaceDescription& d = description_;
  const Eigen::Vector3d rel = p - d.point;
  if (d.type == "cylinder")
    return rel.z() < 0.0 ? -rel.z() : std::max(rel.z() - d.height_m, 0.0);
  if (d.type == "plane")
    return std::hypot(outside(rel.dot(d.u1), 0.5 * d.width1_m),
                      outside(rel.dot(d.u2), 0.5 * d.width2_m));
  const int i = nearestPatch(p);
  double t = 0.0;
  patchDistance(i, p, &t);
  const double length = (section_[i].b - section_[i].a).norm();
  // Only the sides' bottom edges bound the section; the junctions lead to the next patch.
  double across = 0.0;
  if (i == kRightSide && t < 0.0)
    across = -t * length;
  if (i == kLeftSide && t > 1.0)
    across = (t - 1.0) * length;
  return std::hypot(across, outside(tunnelFrame(p).x(), 0.5 * d.length_m));
}

std::vector<OutlineSegment> ReferenceSurface::outline() const
{
  const SurfaceDescription& d = description_;
  std::vector<OutlineSegment> segments;
  if (d.type == "cylinder")
  {
    auto at = [&d](double angle, double h)
    {
      return Eigen::Vector3d(d.point.x() + d.radius_m * std::cos(angle),
                             d.point.y() + d.radius_m * std::sin(angle), d.point.z() + h);
    };
    for (int i = 0; i < kCircleSegments; ++i)
    {
      const double a0 = 2.0 * M_PI * i / kCircleSegments;
      const double a1 = 2.0 * M_PI * (i + 1) / kCircleSegments;
      segments.push_back({"bottom", at(a0, 0.0), at(a1, 0.0), true});
      segments.push_back({"top", at(a0, d.height_m), at(a1, d.height_m), true});
    }
    for (int i = 0; i < kGeneratrices; ++i)
      segments.push_back({"generatrix", at(2.0 * M_PI * i / kGeneratrices, 0.0),
                          at(2.0 * M_PI * i / kGeneratrices, d.height_m), false});
    return segments;
  }
  if (d.type == "plane")
  {
    const Eigen::Vector3d a = 0.5 * d.width1_m * d.u1;
    const Eigen::Vector3d b = 0.5 * d.width2_m * d.u2;
    const Eigen::Vector3d& c = d.point;
    return {{"u1_min", c - a - b, c - a + b, true},
            {"u1_max", c + a - b, c + a + b, true},
            {"u2_min", c - a - b, c + a - b, true},
            {"u2_max", c - a + b, c + a + b, true}};
  }
  const Eigen::Vector3d half = 0.5 * d.length_m * d.u_axis.normalized();
  auto at = [this, &d](const Eigen::Vector2d& q)
  { return Eigen::Vector3d(d.point + q.x() * lateral_ + q.y() * Eigen::Vector3d::UnitZ()); };
  const char* names[3] = {"right", "top", "left"};
  for (int i = 0; i < 3; ++i)
  {
    const Eigen::Vector3d a = at(section_[i].a);
    const Eigen::Vector3d b = at(section_[i].b);
    segments.push_back({std::string(names[i]) + "_start", a - half, b - half, true});
    segments.push_back({std::string(names[i]) + "_end", a + half, b + half, true});
  }
  segments.push_back({"right_bottom", at(section_[0].a) - half, at(section_[0].a) + half, true});
  segments.push_back(
      {"right_top_junction", at(section_[0].b) - half, at(section_[0].b) + half, false});
  segments.push_back(
      {"left_top_junction", at(section_[2].a) - half, at(section_[2].a) + half, false});
  segments.push_back({"left_bottom", at(section_[2].b) - half, at(section_[2].b) + half, true});
  return segments;
}

}  // namespace evaluation
}  // namespace surface_teleop
