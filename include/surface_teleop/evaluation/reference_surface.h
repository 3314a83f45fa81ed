// The flight evaluator's own geometry of the virtual surfaces (ARCHITECTURE.md, section 7): the
// distance from a point to the bounded cylinder, rectangle or three-rectangle tunnel, read from
// the surface YAML (doc/surfaces.md) by its own parser. It shares no code with src/control on
// purpose: a bug in the controller's geometry or surface reader must show in the evaluation
// instead of cancelling out (test/unit/evaluation_reference_surface_test.cpp compares the two).
//
// All positions in `map` (ENU, metres). Thread safety: immutable after construction; every
// method is const.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace evaluation
{
// What a surface file says, in its own words (doc/surfaces.md).
struct SurfaceDescription
{
  std::string type;  // "cylinder", "plane" or "tunnel"
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  double height_m = 0.0;
  Eigen::Vector3d u1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d u2 = Eigen::Vector3d::UnitZ();
  double width1_m = 0.0;
  double width2_m = 0.0;
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();
  double length_m = 0.0;
  double width_bottom_m = 0.0;
  double width_top_m = 0.0;
};

// Parses the `surface:` map of a surface file's text. Throws std::invalid_argument naming the
// key on a missing or malformed key, an unknown type or key, or an invalid geometry.
SurfaceDescription parseSurfaceYaml(const std::string& text);
// The same from a file; the message also names the file.
SurfaceDescription loadSurfaceFile(const std::string& path);

// A straight edge of the surface, for plots. Inner tunnel junctions are not outer edges.
struct OutlineSegment
{
  std::string name;
  Eigen::Vector3d from;
  Eigen::Vector3d to;
  bool outer = true;
};

class ReferenceSurface
{
public:
  // Tunnel patches, looking along u_axis.
  static constexpr int kRightSide = 0;
  static constexpr int kTop = 1;
  static constexpr int kLeftSide = 2;

  explicit ReferenceSurface(const SurfaceDescription& description);

  const SurfaceDescription& description() const
  {
    return description_;
  }

  // Euclidean distance to the closest point of the bounded surface.
  double distance(const Eigen::Vector3d& p) const;
  // How far (m, along the surface) the closest point of the unbounded surface lies beyond the
  // outer edges; zero inside them. Tunnel: on its nearest patch, junctions are not bounds.
  double boundsExcess(const Eigen::Vector3d& p) const;
  // Tunnel: the patch nearest to p (kRightSide, kTop, kLeftSide); -1 on other surfaces.
  int nearestPatch(const Eigen::Vector3d& p) const;
  // Tunnel: p in the tunnel's own frame: (along u_axis from `point`, lateral towards the left
  // side, height above `point`). Other surfaces: p relative to `point`.
  Eigen::Vector3d tunnelFrame(const Eigen::Vector3d& p) const;

  std::vector<OutlineSegment> outline() const;

private:
  // Tunnel patch: a segment of the section (lateral, height) swept along the axis.
  struct SectionSegment
  {
    Eigen::Vector2d a;
    Eigen::Vector2d b;
  };
  // Distance to patch i, and the parameter of the closest point on its section segment
  // (unclamped, 0 at a, 1 at b).
  double patchDistance(int i, const Eigen::Vector3d& p, double* segment_parameter) const;

  SurfaceDescription description_;
  Eigen::Vector3d normal_ = Eigen::Vector3d::UnitY();   // plane: u1 x u2
  Eigen::Vector3d lateral_ = Eigen::Vector3d::UnitY();  // tunnel: towards the left side
  std::array<SectionSegment, 3> section_;               // tunnel: right, top, left
};

}  // namespace evaluation
}  // namespace surface_teleop
