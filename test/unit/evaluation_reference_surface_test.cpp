// The evaluator's geometry against the controller's, on random surfaces and points (inside and
// outside the bounds, at the tunnel's junctions) and on the shipped surface files: two separate
// implementations of the paper's distance indicator must agree.
#include "surface_teleop/control/surface.h"
#include "surface_teleop/control/tunnel_surface.h"
#include "surface_teleop/evaluation/reference_surface.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <random>
#include <string>

namespace surface_teleop
{
namespace evaluation
{
namespace
{
constexpr int kSurfaces = 20;
constexpr int kPointsPerSurface = 500;
constexpr double kTolerance = 1e-9;

class Random
{
public:
  double uniform(double a, double b)
  {
    return std::uniform_real_distribution<double>(a, b)(rng_);
  }
  Eigen::Vector3d unit()
  {
    Eigen::Vector3d v;
    do
      v = Eigen::Vector3d(gauss(), gauss(), gauss());
    while (v.norm() < 1e-3);
    return v.normalized();
  }
  Eigen::Vector3d around(const Eigen::Vector3d& centre, double spread)
  {
    return centre + spread * Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
  }

private:
  double gauss()
  {
    return std::normal_distribution<double>()(rng_);
  }
  std::mt19937 rng_{20200908};
};

control::SurfaceSpec toControlSpec(const SurfaceDescription& d)
{
  control::SurfaceSpec s;
  s.type = d.type == "cylinder" ? control::SurfaceType::kCylinder
           : d.type == "plane"  ? control::SurfaceType::kPlane
                                : control::SurfaceType::kTunnel;
  s.point = d.point;
  s.radius_m = d.radius_m;
  s.height_m = d.height_m;
  s.u1 = d.u1;
  s.u2 = d.u2;
  s.width1_m = d.width1_m;
  s.width2_m = d.width2_m;
  s.u_axis = d.u_axis;
  s.length_m = d.length_m;
  s.width_bottom_m = d.width_bottom_m;
  s.width_top_m = d.width_top_m;
  return s;
}

// Both implementations agree at p on the distance, the bounds excess and the tunnel's patch.
void expectAgree(const ReferenceSurface& reference, const control::Surface& controller,
                 const Eigen::Vector3d& p, const std::string& what)
{
  SCOPED_TRACE(what + " at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
               std::to_string(p.z()) + ")");
  EXPECT_NEAR(reference.distance(p), controller.distance(p), kTolerance);
  EXPECT_NEAR(reference.boundsExcess(p), controller.boundsExcess(p), kTolerance);
  const auto* tunnel = dynamic_cast<const control::TunnelSurface*>(&controller);
  if (!tunnel)
  {
    EXPECT_EQ(reference.nearestPatch(p), -1);
    return;
  }
  // Where two patches are (almost) equally near, either answer is right.
  const int patch = reference.nearestPatch(p);
  const int other = tunnel->closestSubplane(p);
  if (patch != other)
  {
    EXPECT_NEAR(tunnel->subplane(patch).distance(p), tunnel->subplane(other).distance(p), 1e-6);
  }
}

// Random points near the surface (spread) and far off it, plus those near `special` points.
void compareOnRandomPoints(const SurfaceDescription& d, Random* random, double spread,
                           const std::vector<Eigen::Vector3d>& special)
{
  const ReferenceSurface reference(d);
  const control::SurfacePtr controller = control::makeSurface(toControlSpec(d));
  for (int i = 0; i < kPointsPerSurface; ++i)
    expectAgree(reference, *controller, random->around(d.point, spread), d.type + " random");
  for (int i = 0; i < kPointsPerSurface; ++i)
    expectAgree(reference, *controller, random->around(d.point, 3.0 * spread),
                d.type + " far outside");
  for (const Eigen::Vector3d& s : special)
    for (int i = 0; i < 20; ++i)
      expectAgree(reference, *controller, random->around(s, 0.1), d.type + " near an edge");
}

SurfaceDescription randomCylinder(Random* r)
{
  SurfaceDescription d;
  d.type = "cylinder";
  d.point = r->around(Eigen::Vector3d::Zero(), 10.0);
  d.radius_m = r->uniform(0.3, 8.0);
  d.height_m = r->uniform(0.5, 10.0);
  return d;
}

SurfaceDescription randomPlane(Random* r)
{
  SurfaceDescription d;
  d.type = "plane";
  d.point = r->around(Eigen::Vector3d::Zero(), 10.0);
  d.u1 = r->unit();
  Eigen::Vector3d u2 = r->unit();
  u2 = (u2 - u2.dot(d.u1) * d.u1).normalized();
  d.u2 = u2;
  d.width1_m = r->uniform(0.5, 20.0);
  d.width2_m = r->uniform(0.5, 10.0);
  return d;
}

SurfaceDescription randomTunnel(Random* r)
{
  SurfaceDescription d;
  d.type = "tunnel";
  d.point = r->around(Eigen::Vector3d::Zero(), 10.0);
  const double heading = r->uniform(-M_PI, M_PI);
  d.u_axis = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
  d.length_m = r->uniform(1.0, 20.0);
  d.width_bottom_m = r->uniform(1.0, 10.0);
  d.width_top_m = r->uniform(1.0, 10.0);
  d.height_m = r->uniform(0.5, 5.0);
  return d;
}

// The tunnel's four long edges (the two junctions and the two bottom edges), at random
// positions along the axis and just beyond its ends.
std::vector<Eigen::Vector3d> tunnelEdges(const SurfaceDescription& d, Random* r)
{
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(d.u_axis).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 10; ++i)
  {
    const double along = r->uniform(-0.6, 0.6) * d.length_m;
    const Eigen::Vector3d a = d.point + along * d.u_axis;
    points.push_back(a - 0.5 * d.width_top_m * left + d.height_m * up);
    points.push_back(a + 0.5 * d.width_top_m * left + d.height_m * up);
    points.push_back(a - 0.5 * d.width_bottom_m * left);
    points.push_back(a + 0.5 * d.width_bottom_m * left);
  }
  return points;
}

TEST(EvaluationReferenceSurface, AgreesWithTheControllerOnRandomCylinders)
{
  Random r;
  for (int i = 0; i < kSurfaces; ++i)
  {
    const SurfaceDescription d = randomCylinder(&r);
    const Eigen::Vector3d top = d.point + Eigen::Vector3d(d.radius_m, 0.0, d.height_m);
    compareOnRandomPoints(d, &r, d.radius_m + d.height_m,
                          {top, top - d.height_m * Eigen::Vector3d::UnitZ()});
  }
}

TEST(EvaluationReferenceSurface, AgreesWithTheControllerOnRandomPlanes)
{
  Random r;
  for (int i = 0; i < kSurfaces; ++i)
  {
    const SurfaceDescription d = randomPlane(&r);
    const Eigen::Vector3d corner = d.point + 0.5 * d.width1_m * d.u1 + 0.5 * d.width2_m * d.u2;
    compareOnRandomPoints(d, &r, 0.5 * (d.width1_m + d.width2_m), {corner});
  }
}

TEST(EvaluationReferenceSurface, AgreesWithTheControllerOnRandomTunnelsAndAtTheirJunctions)
{
  Random r;
  for (int i = 0; i < kSurfaces; ++i)
  {
    const SurfaceDescription d = randomTunnel(&r);
    compareOnRandomPoints(d, &r, 0.5 * d.length_m + d.width_bottom_m, tunnelEdges(d, &r));
    // The tunnel's own frame (the report's section view) follows its axis, whatever it is.
    const ReferenceSurface reference(d);
    const std::vector<Eigen::Vector3d> edges = tunnelEdges(d, &r);
    const Eigen::Vector3d right_top = reference.tunnelFrame(edges[0]);
    EXPECT_NEAR(right_top.y(), -0.5 * d.width_top_m, 1e-9);
    EXPECT_NEAR(right_top.z(), d.height_m, 1e-9);
    EXPECT_NEAR(reference.tunnelFrame(edges[3]).y(), 0.5 * d.width_bottom_m, 1e-9);
    EXPECT_NEAR(reference.tunnelFrame(d.point + 2.0 * d.u_axis).x(), 2.0, 1e-9);
  }
}

TEST(EvaluationReferenceSurface, AgreesWithTheControllerOnTheShippedSurfaceFiles)
{
  Random r;
  for (const char* name : {"cylinder", "plane", "tunnel"})
  {
    const std::string path =
        std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/surfaces/" + name + ".yaml";
    const SurfaceDescription d = loadSurfaceFile(path);
    EXPECT_EQ(d.type, name);
    std::vector<Eigen::Vector3d> special;
    if (d.type == "tunnel")
      special = tunnelEdges(d, &r);
    compareOnRandomPoints(d, &r, 10.0, special);
  }
}

TEST(EvaluationReferenceSurface, ReadsTheShippedTunnelAsDocumented)
{
  // doc/surfaces.md: `point` is the middle of the bottom base at mid-length; sub-plane 0 is on
  // the right looking along u_axis. The shipped tunnel runs along +x: its right is -y.
  const ReferenceSurface tunnel(
      loadSurfaceFile(std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/surfaces/tunnel.yaml"));
  const SurfaceDescription& d = tunnel.description();
  const Eigen::Vector3d top_middle = d.point + Eigen::Vector3d(0.0, 0.0, d.height_m);
  EXPECT_NEAR(tunnel.distance(top_middle), 0.0, 1e-12);
  EXPECT_EQ(tunnel.nearestPatch(top_middle + Eigen::Vector3d(0.0, 0.0, 0.5)),
            ReferenceSurface::kTop);
  const Eigen::Vector3d right_bottom = d.point - 0.5 * d.width_bottom_m * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(tunnel.distance(right_bottom), 0.0, 1e-12);
  EXPECT_EQ(tunnel.nearestPatch(right_bottom + Eigen::Vector3d(0.0, -0.3, 0.5)),
            ReferenceSurface::kRightSide);
  // 1 m below the right bottom edge: beyond the bound by about a metre along the side.
  EXPECT_NEAR(tunnel.boundsExcess(right_bottom - Eigen::Vector3d(0.0, 0.0, 1.0)),
              std::cos(std::atan2(0.5 * (d.width_bottom_m - d.width_top_m), d.height_m)), 1e-9);
  const Eigen::Vector3d frame = tunnel.tunnelFrame(right_bottom + 2.0 * d.u_axis);
  EXPECT_NEAR(frame.x(), 2.0, 1e-12);
  EXPECT_NEAR(frame.y(), -0.5 * d.width_bottom_m, 1e-12);
  EXPECT_NEAR(frame.z(), 0.0, 1e-12);
}

void expectRefused(const std::string& yaml, const std::string& key)
{
  try
  {
    parseSurfaceYaml(yaml);
    ADD_FAILURE() << "accepted: " << yaml;
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos)
        << "'" << e.what() << "' does not name " << key;
  }
}

TEST(EvaluationReferenceSurface, RefusesMalformedFilesNamingTheKey)
{
  expectRefused("surface: {type: cylinder, point: [0, 0, 1], height: 7}", "radius");
  expectRefused("surface: {type: cylinder, point: [0, 0, 1], radius: -1, height: 7}", "radius");
  expectRefused("surface: {type: cylinder, point: [0, 0], radius: 1, height: 7}", "point");
  expectRefused("surface: {type: cylinder, point: [0, 0, .nan], radius: 1, height: 7}", "point");
  expectRefused("surface: {type: cylinder, point: [0, 0, 1], radius: 1, height: 7, width1: 2}",
                "width1");
  expectRefused("surface: {type: cone, point: [0, 0, 1]}", "type");
  expectRefused(
      "surface: {type: plane, point: [0, 0, 1], u1: [1, 0, 0], u2: [1, 0, 0], "
      "width1: 1, width2: 1}",
      "u2");
  expectRefused(
      "surface: {type: plane, point: [0, 0, 1], u1: [2, 0, 0], u2: [0, 0, 1], "
      "width1: 1, width2: 1}",
      "u1");
  expectRefused(
      "surface: {type: tunnel, point: [0, 0, 0], u_axis: [0, 0, 1], length: 1, "
      "width_bottom: 2, width_top: 1, height: 1}",
      "u_axis");
  expectRefused(
      "surface: {type: tunnel, point: [0, 0, 0], u_axis: [1, 0, 0], length: abc, "
      "width_bottom: 2, width_top: 1, height: 1}",
      "length");
  expectRefused("radius: 3", "surface");
  expectRefused("surface: [1, 2", "YAML");
}

}  // namespace
}  // namespace evaluation
}  // namespace surface_teleop
