// Tunnel T (paper Section II): three planes joined over a trapezoidal section, bottom width
// w_b, top width w_t, height, length L along the horizontal u_axis. `point` is the middle of
// the bottom base line at mid-length.
//
// Sub-planes: 0 right side, 1 top, 2 left side (right and left seen looking along u_axis).
// All three share e2 = u_axis; e3 runs around the section from the right bottom edge over the
// top to the left bottom edge, so that e1 = e2 x e3 faces outward on each, and a constant stick
// input carries the MAV over the whole section.
//
// Anticipation of the plane transitions (an extension): the paper switches sub-plane where the
// MAV is closest to the next one, so the reference velocity turns by the junction's angle in one
// step and the MAV overshoots (up to 40 cm in its flights). With a junction radius rho > 0 the
// reference follows a circular fillet of radius rho around each junction: xi_des and e3 turn
// smoothly, and curvatureAcceleration() gives the centripetal acceleration of the fillet,
// evaluated `anticipation_s` ahead along the MAV's path so that it reaches the vehicle through
// the autopilot's attitude lag in time. rho = 0 is the paper's sharp switch.
#pragma once

#include "surface_teleop/control/plane_surface.h"

#include <array>

namespace surface_teleop
{
namespace control
{
class TunnelSurface : public Surface
{
public:
  static constexpr int kRight = 0;
  static constexpr int kTop = 1;
  static constexpr int kLeft = 2;

  struct Anticipation
  {
    double junction_radius_m = 0.0;  // rho; 0: the paper's sharp switch
    double anticipation_s = 0.25;    // look-ahead of the centripetal feedforward
    // Hysteresis of the sub-plane switch: the previous sub-plane is kept until another is
    // nearer by more than this, so that noise at a junction does not flip the frame (and the
    // automatic yaw) every sample.
    double switch_hysteresis_m = 0.0;
  };

  // Throws std::invalid_argument on non-positive sizes, a non-horizontal axis, or a junction
  // radius whose fillet does not fit on the planes.
  TunnelSurface(const Eigen::Vector3d& base_point, const Eigen::Vector3d& u_axis, double length_m,
                double width_bottom_m, double width_top_m, double height_m,
                const Anticipation& anticipation);

  SurfaceType type() const override
  {
    return SurfaceType::kTunnel;
  }
  // The paper's plane case applied to the sub-plane closest to the MAV.
  Projection project(const Eigen::Vector3d& xi, int previous_subplane = -1) const override;
  double distance(const Eigen::Vector3d& xi) const override;
  double boundsExcess(const Eigen::Vector3d& xi) const override;
  bool automaticYaw(const Eigen::Vector3d& xi, const Projection& projection,
                    double* yaw_rad) const override;
  std::vector<EdgeSegment> outline() const override;
  Eigen::Vector3d curvatureAcceleration(const Projection& projection,
                                        const Eigen::Vector3d& v) const override;

  // Index of the sub-plane closest to xi; `previous_subplane` is kept unless another is nearer
  // by more than the switch hysteresis.
  int closestSubplane(const Eigen::Vector3d& xi, int previous_subplane = -1) const;
  const PlaneSurface& subplane(int index) const
  {
    return planes_.at(index);
  }
  const Eigen::Vector3d& axis() const
  {
    return u_axis_;
  }

private:
  // A fillet in the section plane (coordinates: lateral towards the left, height above base).
  struct Fillet
  {
    Eigen::Vector2d centre;
    Eigen::Vector2d normal_in;   // unit, from the centre to the tangent point on the plane before
    Eigen::Vector2d normal_out;  // unit, to the tangent point on the plane after
    int plane_in;
    int plane_out;
  };

  Eigen::Vector2d section(const Eigen::Vector3d& xi) const;
  Eigen::Vector3d fromSection(double along_m, const Eigen::Vector2d& q) const;
  Eigen::Vector3d sectionVector(const Eigen::Vector2d& v) const;
  // The fillet whose wedge contains section point q, or nullptr.
  const Fillet* filletAt(const Eigen::Vector2d& q) const;
  // On fillet f at section point q: the sub-plane reported, with hysteresis around mid-arc.
  int filletSubplane(const Fillet& f, const Eigen::Vector2d& q, int previous_subplane) const;

  Eigen::Vector3d base_;
  Eigen::Vector3d u_axis_;
  Eigen::Vector3d left_;
  double half_length_m_;
  Anticipation anticipation_;
  std::array<PlaneSurface, 3> planes_;
  std::vector<Fillet> fillets_;
};

}  // namespace control
}  // namespace surface_teleop
