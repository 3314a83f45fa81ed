// Edge velocity filter, paper eqs. (10)-(14): near an outer edge E the component of the
// operator's tangential velocity normal to E is cancelled if outward, or replaced by a
// repulsion inward when closer than d_act / 2. Applied edge after edge, so the MAV slides
// along an edge. Pure functions, thread-safe.
#pragma once

#include "surface_teleop/control/input_shaping.h"
#include "surface_teleop/control/surface.h"

#include <string>
#include <vector>

namespace surface_teleop
{
namespace control
{
struct VelocityFilterConfig
{
  double activation_distance_m = 0.2;  // d_act (paper Section IV: 20 cm)
  double repulsion_gain = 1.0;         // k_rep in (0, 1]
  double max_speed_mps = 0.5;          // v_max of eq. (14)
  // Speed-aware activation (an extension): an outward command v_perp is cancelled from
  // max(d_act, braking_time_s * v_perp) on, the distance the MAV needs to stop through its
  // velocity loop and the autopilot's lag. With the paper's fixed d_act of 20 cm a MAV at
  // 0.5 m/s stops beyond the edge. 0 gives the paper's filter.
  double braking_time_s = 0.6;
  // eq. (13) inside d_act / 2 (an extension when true): keep the more inward of the repulsion
  // and the operator's normal velocity, so that an operator pushing inward is not slowed to the
  // repulsion. False is the paper's law: the repulsion replaces the operator's component.
  bool keep_inward_operator_velocity = true;
  // Brake on the measured outward speed too (an extension): the filter's cases are taken at
  // the distance the MAV will have after braking_time_s at its measured outward speed, so that
  // a gust carrying it outwards at zero stick meets the fence early. False: commanded only.
  bool brake_on_measured_speed = true;
};

std::string validate(const VelocityFilterConfig& config);

// eq. (14): v_rep(d_E) = -k_rep v_max (1 - 2 d_E / d_act), for d_E in [0, d_act / 2]; a MAV
// already past the edge (d_E < 0) gets the full repulsion.
double repulsionVelocity(double edge_distance_m, const VelocityFilterConfig& config);

struct FilteredVelocity
{
  Eigen::Vector2d v_t = Eigen::Vector2d::Zero();  // ~v_des^t in (e2, e3)
  std::vector<std::string> active_edges;          // edges whose filter changed the input
};

// eqs. (10)-(13) over every outer edge of the active (sub-)surface. v_measured_t is the MAV's
// velocity in the same tangential basis (used by brake_on_measured_speed).
FilteredVelocity filterVelocity(const Eigen::Vector2d& v_des_t, const std::vector<EdgeState>& edges,
                                const VelocityFilterConfig& config,
                                const Eigen::Vector2d& v_measured_t = Eigen::Vector2d::Zero());

// The reference after the fence (an extension): `previous` moved towards `fenced.v_t` at most
// max_acceleration_mps2 * dt_s (slewTangentialVelocity), except that along the outward
// direction of every edge in fenced.active_edges it is never more outward than fenced.v_t. The
// fence brakes and repels at once; its release is slew-limited. Without it, a MAV pushed into an
// edge that drifts out of the activation zone got the operator's outward speed back as a step,
// was cancelled again at the zone's border, and in a corner (two edges) that relay could grow
// into a limit cycle (doc/benchmarks.md, "robustness").
Eigen::Vector2d slewFencedVelocity(const Eigen::Vector2d& previous, const FilteredVelocity& fenced,
                                   const std::vector<EdgeState>& edges, double dt_s,
                                   const InputShapingConfig& config);

}  // namespace control
}  // namespace surface_teleop
