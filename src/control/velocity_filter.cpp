#include "surface_teleop/control/velocity_filter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace surface_teleop
{
namespace control
{
std::string validate(const VelocityFilterConfig& c)
{
  std::ostringstream out;
  if (!(c.activation_distance_m > 0.0) || !std::isfinite(c.activation_distance_m))
    out << "activation_distance_m must be positive (got " << c.activation_distance_m << ")";
  else if (!(c.repulsion_gain > 0.0) || !(c.repulsion_gain <= 1.0))
    out << "repulsion_gain must be in (0, 1] (got " << c.repulsion_gain << ")";
  else if (!(c.max_speed_mps > 0.0) || !std::isfinite(c.max_speed_mps))
    out << "max_speed_mps must be positive (got " << c.max_speed_mps << ")";
  else if (!(c.braking_time_s >= 0.0) || !(c.braking_time_s <= 5.0))
    out << "braking_time_s must be in [0, 5] (got " << c.braking_time_s << ")";
  return out.str();
}

double repulsionVelocity(double edge_distance_m, const VelocityFilterConfig& c)
{
  const double d = std::max(0.0, edge_distance_m);
  return -c.repulsion_gain * c.max_speed_mps * (1.0 - 2.0 * d / c.activation_distance_m);
}

FilteredVelocity filterVelocity(const Eigen::Vector2d& v_des_t, const std::vector<EdgeState>& edges,
                                const VelocityFilterConfig& c, const Eigen::Vector2d& v_measured_t)
{
  FilteredVelocity result;
  Eigen::Vector2d v = v_des_t;
  for (const EdgeState& edge : edges)
  {
    // eq. (10): v = v_E u_E + v_E^perp u_E^perp; eq. (12): v_E is kept.
    const double v_perp = v.dot(edge.outward_t);
    // Where the MAV will be after braking_time_s at the outward speed nobody asked for (a
    // gust); the commanded part is already braked by the speed-aware activation below.
    const double unasked_outward =
        c.brake_on_measured_speed
            ? std::max(0.0, v_measured_t.dot(edge.outward_t) - std::max(0.0, v_perp))
            : 0.0;
    const double d = edge.distance_m - c.braking_time_s * unasked_outward;
    const double activation =
        std::max(c.activation_distance_m, c.braking_time_s * std::max(0.0, v_perp));
    if (d > activation)
      continue;  // far from E: unchanged (third case of eq. 13)
    const Eigen::Vector2d v_along = v - v_perp * edge.outward_t;
    double v_perp_filtered = v_perp;
    if (d <= 0.5 * c.activation_distance_m)
      // eq. (13)-(14): repulsion. The paper replaces the operator's normal component outright,
      // which stops a MAV at d_act / 2 even when the operator pushes inward; keeping the more
      // inward of the two leaves the guarantee intact and the operator free to leave.
      v_perp_filtered = c.keep_inward_operator_velocity ? std::min(repulsionVelocity(d, c), v_perp)
                                                        : repulsionVelocity(d, c);
    else if (v_perp > 0.0)
      v_perp_filtered = 0.0;  // eq. (13): outward component cancelled
    if (v_perp_filtered != v_perp || d <= 0.5 * c.activation_distance_m)
      result.active_edges.push_back(edge.name);
    v = v_along + v_perp_filtered * edge.outward_t;  // eq. (11)
  }
  result.v_t = v;
  return result;
}

Eigen::Vector2d slewFencedVelocity(const Eigen::Vector2d& previous, const FilteredVelocity& fenced,
                                   const std::vector<EdgeState>& edges, double dt_s,
                                   const InputShapingConfig& c)
{
  Eigen::Vector2d v = slewTangentialVelocity(previous, fenced.v_t, dt_s, c);
  // Two passes: in a corner, the second edge's correction may undo part of the first's when
  // their normals are not orthogonal (each pass only removes outward excess).
  for (int pass = 0; pass < 2; ++pass)
    for (const EdgeState& edge : edges)
    {
      if (std::find(fenced.active_edges.begin(), fenced.active_edges.end(), edge.name) ==
          fenced.active_edges.end())
        continue;
      const double excess = v.dot(edge.outward_t) - fenced.v_t.dot(edge.outward_t);
      if (excess > 0.0)
        v -= excess * edge.outward_t;
    }
  return v;
}

}  // namespace control
}  // namespace surface_teleop
