#include "surface_teleop/control/tunnel_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surface_teleop
{
namespace control
{
namespace
{
// Tie margin for the sub-plane choice when no hysteresis is set: within it the previous
// sub-plane is kept, so that a MAV flying exactly along a junction keeps its frame.
constexpr double kSwitchTieM = 1e-6;

PlaneSurface::EdgeOptions edgeOptions(const std::string& side, const std::string& u2_min,
                                      bool u2_min_outer, const std::string& u2_max,
                                      bool u2_max_outer)
{
  PlaneSurface::EdgeOptions options;
  options.names = {{side + "_start", side + "_end", u2_min, u2_max}};
  options.outer = {{true, true, u2_min_outer, u2_max_outer}};
  return options;
}

std::array<PlaneSurface, 3> makePlanes(const Eigen::Vector3d& base, const Eigen::Vector3d& u_axis,
                                       double length, double w_bottom, double w_top, double height)
{
  if (!base.allFinite() || !(length > 0.0) || !(w_bottom > 0.0) || !(w_top > 0.0) ||
      !(height > 0.0) || std::abs(u_axis.norm() - 1.0) > 1e-3 || std::abs(u_axis.z()) > 1e-3)
    throw std::invalid_argument("tunnel needs positive sizes and a horizontal unit u_axis");
  const Eigen::Vector3d axis = Eigen::Vector3d(u_axis.x(), u_axis.y(), 0.0).normalized();
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(axis);  // looking along u_axis
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d right_bottom = base - 0.5 * w_bottom * left;
  const Eigen::Vector3d right_top = base - 0.5 * w_top * left + height * up;
  const Eigen::Vector3d left_top = base + 0.5 * w_top * left + height * up;
  const Eigen::Vector3d left_bottom = base + 0.5 * w_bottom * left;
  const Eigen::Vector3d right_up = right_top - right_bottom;
  const Eigen::Vector3d left_down = left_bottom - left_top;
  // e3 runs right bottom -> right top -> left top -> left bottom; e1 = e2 ^ e3 faces out.
  return {
      {PlaneSurface(0.5 * (right_bottom + right_top), axis, right_up.normalized(), length,
                    right_up.norm(),
                    edgeOptions("right", "right_bottom", true, "right_top_junction", false)),
       PlaneSurface(base + height * up, axis, left, length, w_top,
                    edgeOptions("top", "top_right_junction", false, "top_left_junction", false)),
       PlaneSurface(0.5 * (left_top + left_bottom), axis, left_down.normalized(), length,
                    left_down.norm(),
                    edgeOptions("left", "left_top_junction", false, "left_bottom", true))}};
}

}  // namespace

TunnelSurface::TunnelSurface(const Eigen::Vector3d& base_point, const Eigen::Vector3d& u_axis,
                             double length_m, double width_bottom_m, double width_top_m,
                             double height_m, const Anticipation& anticipation)
  : base_(base_point),
    u_axis_(u_axis.normalized()),
    left_(Eigen::Vector3d::UnitZ().cross(u_axis_).normalized()),
    half_length_m_(0.5 * length_m),
    anticipation_(anticipation),
    planes_(makePlanes(base_point, u_axis, length_m, width_bottom_m, width_top_m, height_m))
{
  const double rho = anticipation.junction_radius_m;
  if (!(rho >= 0.0) || !std::isfinite(rho) || !(anticipation.anticipation_s >= 0.0) ||
      !(anticipation.anticipation_s <= 2.0))
    throw std::invalid_argument("tunnel junction radius must be >= 0, anticipation in [0, 2] s");
  if (!(anticipation.switch_hysteresis_m >= 0.0) || !(anticipation.switch_hysteresis_m <= 1.0))
    throw std::invalid_argument("tunnel switch hysteresis must be in [0, 1] m");
  if (rho == 0.0)
    return;
  // Section polyline: right bottom, right top, left top, left bottom.
  const std::array<Eigen::Vector2d, 4> p = {{{-0.5 * width_bottom_m, 0.0},
                                             {-0.5 * width_top_m, height_m},
                                             {0.5 * width_top_m, height_m},
                                             {0.5 * width_bottom_m, 0.0}}};
  for (int j = 1; j <= 2; ++j)
  {
    const Eigen::Vector2d d_in = (p[j] - p[j - 1]).normalized();
    const Eigen::Vector2d d_out = (p[j + 1] - p[j]).normalized();
    const double turn = std::acos(std::clamp(d_in.dot(d_out), -1.0, 1.0));
    const double tangent = rho * std::tan(0.5 * turn);
    if (tangent > 0.5 * std::min((p[j] - p[j - 1]).norm(), (p[j + 1] - p[j]).norm()))
      throw std::invalid_argument("tunnel junction radius " + std::to_string(rho) +
                                  " m does not fit on the planes");
    // The section is convex and run clockwise: the centre is on the right of the path.
    const Eigen::Vector2d right_of_in(d_in.y(), -d_in.x());
    const Eigen::Vector2d right_of_out(d_out.y(), -d_out.x());
    Fillet f;
    f.centre = p[j] - tangent * d_in + rho * right_of_in;
    f.normal_in = -right_of_in;
    f.normal_out = -right_of_out;
    f.plane_in = j - 1;
    f.plane_out = j;
    fillets_.push_back(f);
  }
}

Eigen::Vector2d TunnelSurface::section(const Eigen::Vector3d& xi) const
{
  const Eigen::Vector3d rel = xi - base_;
  return Eigen::Vector2d(left_.dot(rel), rel.z());
}

Eigen::Vector3d TunnelSurface::sectionVector(const Eigen::Vector2d& v) const
{
  return v.x() * left_ + v.y() * Eigen::Vector3d::UnitZ();
}

Eigen::Vector3d TunnelSurface::fromSection(double along_m, const Eigen::Vector2d& q) const
{
  return base_ + along_m * u_axis_ + sectionVector(q);
}

const TunnelSurface::Fillet* TunnelSurface::filletAt(const Eigen::Vector2d& q) const
{
  for (const Fillet& f : fillets_)
  {
    const Eigen::Vector2d r = q - f.centre;
    auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b)
    { return a.x() * b.y() - a.y() * b.x(); };
    // Between the two normals (the wedge is narrower than a half-turn).
    const double turn = cross(f.normal_in, f.normal_out);
    if (r.norm() > 1e-9 && r.dot(f.normal_in + f.normal_out) > 0.0 &&
        cross(f.normal_in, r) * turn >= 0.0 && cross(r, f.normal_out) * turn >= 0.0)
      return &f;
  }
  return nullptr;
}

Eigen::Vector3d TunnelSurface::curvatureAcceleration(const Projection& projection,
                                                     const Eigen::Vector3d& v) const
{
  if (fillets_.empty())
    return Eigen::Vector3d::Zero();
  const double v3 = v.dot(projection.frame.e3);
  // Where the MAV will be once the autopilot has tilted: anticipate the fillet's turn.
  const Eigen::Vector3d ahead =
      projection.xi_des + anticipation_.anticipation_s * v3 * projection.frame.e3;
  const Eigen::Vector2d q = section(ahead);
  const Fillet* f = filletAt(q);
  if (!f)
    return Eigen::Vector3d::Zero();
  const Eigen::Vector2d towards_centre = (f->centre - q).normalized();
  return (v3 * v3 / anticipation_.junction_radius_m) * sectionVector(towards_centre);
}

int TunnelSurface::filletSubplane(const Fillet& f, const Eigen::Vector2d& q,
                                  int previous_subplane) const
{
  // The plane whose tangent point is nearer: the switch happens mid-arc. rho - r . n is the
  // section point's signed offset from each plane's line, so the lead is in metres.
  const Eigen::Vector2d r = q - f.centre;
  const double over_in = r.dot(f.normal_in);
  const double over_out = r.dot(f.normal_out);
  const int nearer = over_in >= over_out ? f.plane_in : f.plane_out;
  if (previous_subplane == f.plane_in || previous_subplane == f.plane_out)
  {
    const double lead = previous_subplane == f.plane_in ? over_out - over_in : over_in - over_out;
    if (lead <= anticipation_.switch_hysteresis_m)
      return previous_subplane;
  }
  return nearer;
}

int TunnelSurface::closestSubplane(const Eigen::Vector3d& xi, int previous_subplane) const
{
  const double keep_m = std::max(kSwitchTieM, anticipation_.switch_hysteresis_m);
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i)
  {
    const double d = planes_[i].distance(xi);
    if (d < best_distance - kSwitchTieM)
    {
      best = i;
      best_distance = d;
    }
  }
  if (previous_subplane >= 0 && previous_subplane < 3 && previous_subplane != best &&
      planes_[previous_subplane].distance(xi) <= best_distance + keep_m)
    return previous_subplane;
  return best;
}

Projection TunnelSurface::project(const Eigen::Vector3d& xi, int previous_subplane) const
{
  const Eigen::Vector2d q = section(xi);
  if (const Fillet* f = filletAt(q))
  {
    // On the fillet: orthogonal projection onto the arc; e1 radial, e2 = u_axis, e3 = e1 ^ e2.
    const Eigen::Vector2d radial = (q - f->centre).normalized();
    const double along = saturate(u_axis_.dot(xi - base_), -half_length_m_, half_length_m_);
    Projection p;
    p.xi_des = fromSection(along, f->centre + anticipation_.junction_radius_m * radial);
    p.frame.e1 = sectionVector(radial);
    p.frame.e2 = u_axis_;
    p.frame.e3 = p.frame.e1.cross(p.frame.e2);
    p.subplane = filletSubplane(*f, q, previous_subplane);
    const std::string side = p.subplane == kRight ? "right" : p.subplane == kTop ? "top" : "left";
    const double s2 = u_axis_.dot(xi - base_);
    p.edges.push_back({side + "_start", s2 + half_length_m_, Eigen::Vector2d(-1.0, 0.0)});
    p.edges.push_back({side + "_end", half_length_m_ - s2, Eigen::Vector2d(1.0, 0.0)});
    return p;
  }
  const int index = closestSubplane(xi, previous_subplane);
  Projection p = planes_[index].project(xi);
  p.subplane = index;
  return p;
}

double TunnelSurface::distance(const Eigen::Vector3d& xi) const
{
  return std::min({planes_[0].distance(xi), planes_[1].distance(xi), planes_[2].distance(xi)});
}

double TunnelSurface::boundsExcess(const Eigen::Vector3d& xi) const
{
  return planes_[closestSubplane(xi)].boundsExcess(xi);
}

bool TunnelSurface::automaticYaw(const Eigen::Vector3d& xi, const Projection& projection,
                                 double* yaw_rad) const
{
  if (projection.subplane == kTop)
  {
    *yaw_rad = std::atan2(u_axis_.y(), u_axis_.x());  // colinear with u_axis on the top
    return true;
  }
  const int index = projection.subplane >= 0 ? projection.subplane : closestSubplane(xi);
  return planes_[index].automaticYaw(xi, projection, yaw_rad);
}

std::vector<EdgeSegment> TunnelSurface::outline() const
{
  std::vector<EdgeSegment> segments;
  for (const PlaneSurface& plane : planes_)
  {
    for (const EdgeSegment& s : plane.outline())
      segments.push_back(s);
  }
  return segments;
}

}  // namespace control
}  // namespace surface_teleop
