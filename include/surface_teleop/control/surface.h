// Virtual reference surfaces of the paper's Section II (Fig. 1): cylinder C, plane P, tunnel T.
//
// All positions and vectors are in the inertial frame I = `map` (ENU, z up, metres).
// Thread safety: surfaces are immutable after construction; every method is const and may be
// called from several threads.
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace control
{
enum class SurfaceType
{
  kCylinder = 1,
  kPlane = 2,
  kTunnel = 3
};

std::string toString(SurfaceType type);

// Surface frame (P; e1, e2, e3): e1 is the outward normal, (e2, e3) the tangential basis.
struct SurfaceFrame
{
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();
  Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
};

// An outer edge E as seen by the velocity filter, eqs. (10)-(14): the MAV's distance d_E to it
// and the unit vector u_E^perp normal to E, facing outward, in tangential coordinates (e2, e3).
struct EdgeState
{
  std::string name;
  double distance_m = 0.0;  // negative when the MAV is already past the edge
  Eigen::Vector2d outward_t = Eigen::Vector2d::UnitX();
};

// Result of the constant-altitude, boundary-saturated projection, eqs. (1)-(7).
struct Projection
{
  Eigen::Vector3d xi_des = Eigen::Vector3d::Zero();
  SurfaceFrame frame;            // frame at xi_des
  int subplane = -1;             // tunnel: 0 right side, 1 top, 2 left side; -1 otherwise
  std::vector<EdgeState> edges;  // outer edges of the active (sub-)surface
};

// A straight edge segment, for display (rviz markers).
struct EdgeSegment
{
  std::string name;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  bool outer = true;  // inner tunnel junctions are not filtered
};

class Surface
{
public:
  virtual ~Surface() = default;

  virtual SurfaceType type() const = 0;

  // xi_des, the frame there and the outer edges with the MAV's distance to each.
  // `previous_subplane` lets the tunnel keep its sub-plane on exact ties (-1: none).
  virtual Projection project(const Eigen::Vector3d& xi, int previous_subplane = -1) const = 0;

  // Euclidean distance from xi to the bounded surface (the paper's performance indicator).
  virtual double distance(const Eigen::Vector3d& xi) const = 0;

  // How far (m, along the surface) the projection of xi lies beyond the surface's outer edges;
  // zero inside the bounds. Inner tunnel junctions are not bounds.
  virtual double boundsExcess(const Eigen::Vector3d& xi) const = 0;

  // Yaw of the automatic orientation mode at the projection (rad, ENU). False when the surface
  // gives no direction there (a horizontal plane).
  virtual bool automaticYaw(const Eigen::Vector3d& xi, const Projection& projection,
                            double* yaw_rad) const = 0;

  // Rate of change of automaticYaw() for a MAV moving at velocity v (rad/s): zero where the
  // automatic heading is fixed (planes).
  virtual double automaticYawRate(const Projection& projection, const Eigen::Vector3d& v) const
  {
    (void)projection;
    (void)v;
    return 0.0;
  }

  // Acceleration that keeps a MAV moving at velocity v on the surface (the centripetal
  // acceleration of a curved surface, zero on a plane). Used as a feedforward of eq. (16).
  virtual Eigen::Vector3d curvatureAcceleration(const Projection& projection,
                                                const Eigen::Vector3d& v) const
  {
    (void)projection;
    (void)v;
    return Eigen::Vector3d::Zero();
  }

  // Edges (and, for a cylinder, sampled circles) to draw the surface.
  virtual std::vector<EdgeSegment> outline() const = 0;
};

using SurfacePtr = std::shared_ptr<const Surface>;

// Plain description of a surface with the paper's parameterisation, as read from YAML or the
// set_surface service. Only the fields of `type` are used.
struct SurfaceSpec
{
  SurfaceType type = SurfaceType::kCylinder;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // C: axis point at the bottom; P: centre;
                                                      // T: middle of the bottom base, mid-length
  double radius_m = 0.0;                              // C
  double height_m = 0.0;                              // C, T
  Eigen::Vector3d u1 = Eigen::Vector3d::UnitX();      // P
  Eigen::Vector3d u2 = Eigen::Vector3d::UnitZ();      // P
  double width1_m = 0.0;                              // P, along u1
  double width2_m = 0.0;                              // P, along u2
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();  // T, horizontal
  double length_m = 0.0;                              // T
  double width_bottom_m = 0.0;                        // T
  double width_top_m = 0.0;                           // T
};

// Checks a spec; returns an empty string when valid, else the reason it is refused.
std::string validate(const SurfaceSpec& spec);

// How the controller follows a surface, beyond its geometry (extensions of the paper).
struct SurfaceOptions
{
  // Tunnel: radius of the reference's fillet at the two junctions (0: the paper's sharp
  // switch between sub-planes) and the look-ahead of its centripetal feedforward.
  double tunnel_junction_radius_m = 0.0;
  double anticipation_s = 0.25;
  // Tunnel: the sub-plane in use is kept until another is nearer by more than this (0: the
  // paper's switch at the tie).
  double tunnel_switch_hysteresis_m = 0.0;
};

// Builds the surface; throws std::invalid_argument with validate()'s reason when invalid, or
// when the options do not fit the surface.
SurfacePtr makeSurface(const SurfaceSpec& spec, const SurfaceOptions& options = SurfaceOptions());

// sat_a^b(x), eq. (3).
inline double saturate(double x, double a, double b)
{
  return x < a ? a : (x > b ? b : x);
}

}  // namespace control
}  // namespace surface_teleop
