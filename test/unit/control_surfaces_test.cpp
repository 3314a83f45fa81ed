// Surfaces of the paper's Section II: the projection xi_des (eqs. 1-7), frames, edges, the
// tunnel's sub-plane choice and the refusal of malformed surfaces.
#include "surface_teleop/control/cylinder_surface.h"
#include "surface_teleop/control/plane_surface.h"
#include "surface_teleop/control/tunnel_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace surface_teleop::control;
using Eigen::Vector3d;

namespace
{
constexpr double kEps = 1e-9;

SurfaceSpec paperCylinder()
{
  SurfaceSpec s;
  s.type = SurfaceType::kCylinder;
  s.point = Vector3d(0.0, 0.0, 1.0);  // 1 m above the ground
  s.radius_m = 4.5;
  s.height_m = 7.0;
  return s;
}

SurfaceSpec paperPlane()
{
  SurfaceSpec s;
  s.type = SurfaceType::kPlane;
  s.point = Vector3d(0.0, 0.0, 3.5);  // bottom edge 1 m above the ground
  s.u1 = Vector3d::UnitX();
  s.u2 = Vector3d::UnitZ();
  s.width1_m = 19.0;
  s.width2_m = 5.0;
  return s;
}

SurfaceSpec paperTunnel()
{
  SurfaceSpec s;
  s.type = SurfaceType::kTunnel;
  s.point = Vector3d::Zero();
  s.u_axis = Vector3d::UnitX();
  s.length_m = 16.5;
  s.height_m = 3.0;
  s.width_bottom_m = 8.0;
  s.width_top_m = 5.0;
  return s;
}

void expectFrameOrthonormal(const SurfaceFrame& f)
{
  EXPECT_NEAR(f.e1.norm(), 1.0, kEps);
  EXPECT_NEAR(f.e2.norm(), 1.0, kEps);
  EXPECT_NEAR(f.e3.norm(), 1.0, kEps);
  EXPECT_NEAR(f.e1.dot(f.e2), 0.0, kEps);
  EXPECT_NEAR(f.e2.dot(f.e3), 0.0, kEps);
  EXPECT_LT((f.e2.cross(f.e3) - f.e1).norm(), kEps);  // right-handed, e1 = e2 ^ e3
}

}  // namespace

TEST(CylinderSurface, GivenMavOutsideWhenProjectedThenRadialAtSameAltitude)
{
  const SurfacePtr c = makeSurface(paperCylinder());
  const Projection p = c->project(Vector3d(10.0, 0.0, 3.0));
  EXPECT_LT((p.xi_des - Vector3d(4.5, 0.0, 3.0)).norm(), kEps);  // eq. (1)
  EXPECT_LT((p.frame.e1 - Vector3d::UnitX()).norm(), kEps);      // e_r
  EXPECT_LT((p.frame.e2 - Vector3d::UnitY()).norm(), kEps);      // e_theta
  expectFrameOrthonormal(p.frame);
  EXPECT_NEAR(c->distance(Vector3d(10.0, 0.0, 3.0)), 5.5, kEps);
}

TEST(CylinderSurface, GivenMavAboveTopWhenProjectedThenHeightSaturated)
{
  const SurfacePtr c = makeSurface(paperCylinder());
  const Projection p = c->project(Vector3d(0.0, 3.0, 9.5));
  EXPECT_LT((p.xi_des - Vector3d(0.0, 4.5, 8.0)).norm(), kEps);  // sat_0^h, eq. (3)
  ASSERT_EQ(p.edges.size(), 2u);                                 // bottom and top edges
  EXPECT_NEAR(p.edges[1].distance_m, -1.5, kEps);                // past the top edge
}

TEST(CylinderSurface, GivenAnyPositionThenXiDesOnSurfaceInsideBoundsAndAltitudeKept)
{
  const SurfacePtr c = makeSurface(paperCylinder());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-12.0, 12.0), z(-1.0, 10.0);
  for (int i = 0; i < 2000; ++i)
  {
    const Vector3d xi(xy(rng), xy(rng), z(rng));
    const Projection p = c->project(xi);
    EXPECT_LT(c->distance(p.xi_des), 1e-9);
    EXPECT_GE(p.xi_des.z(), 1.0 - kEps);
    EXPECT_LE(p.xi_des.z(), 8.0 + kEps);
    if (xi.z() >= 1.0 && xi.z() <= 8.0)
      EXPECT_NEAR(p.xi_des.z(), xi.z(), kEps);
  }
}

TEST(Surfaces, BoundsExcessCountsOnlyOuterEdges)
{
  const SurfacePtr c = makeSurface(paperCylinder());
  EXPECT_NEAR(c->boundsExcess(Vector3d(9.0, 0.0, 8.3)), 0.3, kEps);  // above the top edge
  EXPECT_EQ(c->boundsExcess(Vector3d(9.0, 0.0, 4.0)), 0.0);          // far out, but in bounds
  const SurfacePtr p = makeSurface(paperPlane());
  EXPECT_NEAR(p->boundsExcess(Vector3d(9.9, -1.0, 6.3)), 0.5, kEps);  // 0.4 right, 0.3 up
  const SurfacePtr t = makeSurface(paperTunnel());
  EXPECT_EQ(t->boundsExcess(Vector3d(0.0, -2.6, 3.1)), 0.0);  // over a junction: not a bound
  EXPECT_NEAR(t->boundsExcess(Vector3d(8.45, 0.0, 3.2)), 0.2, kEps);  // past the top's end
}

TEST(CylinderSurface, AutomaticYawPointsTowardsTheAxis)
{
  const SurfacePtr c = makeSurface(paperCylinder());
  const Vector3d xi(0.0, -6.0, 2.0);
  double yaw = 0.0;
  ASSERT_TRUE(c->automaticYaw(xi, c->project(xi), &yaw));
  EXPECT_NEAR(yaw, M_PI / 2.0, kEps);  // from the south, look north
}

TEST(PlaneSurface, GivenVerticalPlaneThenOrthonormalProjectionSaturatedToWidths)
{
  const SurfacePtr p = makeSurface(paperPlane());
  const Projection a = p->project(Vector3d(2.0, -3.0, 4.0));
  EXPECT_LT((a.xi_des - Vector3d(2.0, 0.0, 4.0)).norm(), kEps);
  const Projection b = p->project(Vector3d(12.0, -1.0, 7.0));
  EXPECT_LT((b.xi_des - Vector3d(9.5, 0.0, 6.0)).norm(), kEps);  // eq. (4): top-right corner
  expectFrameOrthonormal(a.frame);
  EXPECT_LT((a.frame.e1 - Vector3d(0.0, -1.0, 0.0)).norm(), kEps);  // u1 ^ u2
  ASSERT_EQ(a.edges.size(), 4u);
}

TEST(PlaneSurface, GivenTiltedPlaneThenProjectionKeepsAltitude)
{
  // Hand-worked eq. (5)-(7): plane through the origin tilted 30 deg from the vertical.
  SurfaceSpec s = paperPlane();
  s.point = Vector3d::Zero();
  s.u2 = Vector3d(0.0, std::sin(M_PI / 6), std::cos(M_PI / 6));
  s.width2_m = 20.0;
  const auto plane = std::static_pointer_cast<const PlaneSurface>(makeSurface(s));
  EXPECT_FALSE(plane->isVertical());
  EXPECT_FALSE(plane->isHorizontal());
  const Vector3d xi(0.5, -1.0, 1.0);
  const Projection p = plane->project(xi);
  // At z = 1 the plane passes y = tan(30 deg): d = 1.366, |n|^2 = 0.75.
  EXPECT_LT((p.xi_des - Vector3d(0.5, std::tan(M_PI / 6), 1.0)).norm(), 1e-9);
  EXPECT_NEAR(plane->signedDistance(p.xi_des), 0.0, 1e-12);

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int i = 0; i < 500; ++i)
  {
    const Vector3d q(u(rng), u(rng), u(rng));
    const Projection pq = plane->project(q);
    EXPECT_NEAR(pq.xi_des.z(), q.z(), 1e-9);  // unsaturated here: the altitude is kept
    EXPECT_NEAR(plane->signedDistance(pq.xi_des), 0.0, 1e-9);
  }
}

TEST(PlaneSurface, GivenHorizontalPlaneThenOrthonormalProjection)
{
  SurfaceSpec s = paperPlane();
  s.u1 = Vector3d::UnitX();
  s.u2 = Vector3d::UnitY();
  s.point = Vector3d(0.0, 0.0, 3.0);
  const auto plane = std::static_pointer_cast<const PlaneSurface>(makeSurface(s));
  EXPECT_TRUE(plane->isHorizontal());
  const Projection p = plane->project(Vector3d(1.0, 2.0, 5.0));
  EXPECT_LT((p.xi_des - Vector3d(1.0, 2.0, 3.0)).norm(), kEps);
  double yaw = 0.0;
  EXPECT_FALSE(plane->automaticYaw(Vector3d(1.0, 2.0, 5.0), p, &yaw));
}

TEST(PlaneSurface, AutomaticYawLooksAtTheStructure)
{
  const SurfacePtr p = makeSurface(paperPlane());  // e1 = -y: the structure is at +y
  double yaw = 0.0;
  const Vector3d xi(0.0, -1.0, 3.0);
  ASSERT_TRUE(p->automaticYaw(xi, p->project(xi), &yaw));
  EXPECT_NEAR(yaw, M_PI / 2.0, kEps);
}

TEST(TunnelSurface, SubplanesFaceOutwardAndShareTheAxis)
{
  const auto t = std::static_pointer_cast<const TunnelSurface>(makeSurface(paperTunnel()));
  EXPECT_LT(t->subplane(TunnelSurface::kRight).frame().e1.y(), 0.0);
  EXPECT_GT(t->subplane(TunnelSurface::kRight).frame().e1.z(), 0.0);
  EXPECT_LT((t->subplane(TunnelSurface::kTop).frame().e1 - Vector3d::UnitZ()).norm(), kEps);
  EXPECT_GT(t->subplane(TunnelSurface::kLeft).frame().e1.y(), 0.0);
  for (int i = 0; i < 3; ++i)
  {
    expectFrameOrthonormal(t->subplane(i).frame());
    EXPECT_LT((t->subplane(i).frame().e2 - Vector3d::UnitX()).norm(), kEps);
  }
  // Eight outer edges in all (paper Section II): 3 + 2 + 3.
  size_t edges = 0;
  for (int i = 0; i < 3; ++i)
    edges += t->subplane(i).project(Vector3d::Zero()).edges.size();
  EXPECT_EQ(edges, 8u);
}

TEST(TunnelSurface, ClosestSubplaneIsUsedAsThePaperSays)
{
  const SurfacePtr t = makeSurface(paperTunnel());
  // Above the top: 0.4 m from the top, 0.64 m from the right side's upper edge.
  Projection p = t->project(Vector3d(1.0, -2.0, 3.4));
  EXPECT_EQ(p.subplane, TunnelSurface::kTop);
  EXPECT_LT((p.xi_des - Vector3d(1.0, -2.0, 3.0)).norm(), kEps);
  // Beside the right side near the junction: 0.58 m from the side, 0.71 m from the top.
  p = t->project(Vector3d(1.0, -3.2, 2.9));
  EXPECT_EQ(p.subplane, TunnelSurface::kRight);
  EXPECT_NEAR(p.xi_des.z(), 2.9, kEps);  // constant altitude on the slanted side
  // Right side at z = 1.5: y = -(4 - 1.5 * 1.5 / 3) = -3.25.
  p = t->project(Vector3d(0.0, -5.0, 1.5));
  EXPECT_EQ(p.subplane, TunnelSurface::kRight);
  EXPECT_LT((p.xi_des - Vector3d(0.0, -3.25, 1.5)).norm(), kEps);
  p = t->project(Vector3d(0.0, 5.0, 1.5));
  EXPECT_EQ(p.subplane, TunnelSurface::kLeft);
  EXPECT_LT((p.xi_des - Vector3d(0.0, 3.25, 1.5)).norm(), kEps);
  double yaw = 1.0;
  ASSERT_TRUE(
      t->automaticYaw(Vector3d(1.0, -2.0, 3.4), t->project(Vector3d(1.0, -2.0, 3.4)), &yaw));
  EXPECT_NEAR(yaw, 0.0, kEps);  // top: colinear with u_axis
}

TEST(TunnelSurface, GivenAnyPositionThenXiDesOnTheTunnel)
{
  const SurfacePtr t = makeSurface(paperTunnel());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-10.0, 10.0), y(-7.0, 7.0), z(-0.5, 5.0);
  for (int i = 0; i < 2000; ++i)
  {
    const Projection p = t->project(Vector3d(x(rng), y(rng), z(rng)));
    EXPECT_LT(t->distance(p.xi_des), 1e-9);
    EXPECT_LE(std::abs(p.xi_des.x()), 8.25 + kEps);
  }
}

TEST(TunnelSurface, GivenJunctionRadiusThenReferenceTurnsSmoothlyOverTheJunction)
{
  const SurfaceSpec spec = paperTunnel();
  const SurfacePtr sharp = makeSurface(spec);
  const SurfacePtr round = makeSurface(spec, SurfaceOptions{0.25, 0.25});
  // Right-top junction at (y, z) = (-2.5, 3); exterior angle 63.4 deg: the fillet cuts the
  // corner by rho (1 / cos(theta / 2) - 1) = 4.4 cm at most.
  const double max_cut = 0.25 * (1.0 / std::cos(0.5 * std::acos(1.5 / std::hypot(1.5, 3.0))) - 1.0);
  Vector3d previous_e3 = Vector3d::Zero();
  int switches = 0, previous_subplane = -1;
  // Walk outside the tunnel around the junction, 10 cm off the sharp surface.
  for (int i = 0; i <= 200; ++i)
  {
    const double a = -0.4 + 1.3 * i / 200.0;  // from the right side's normal to the top's
    const Vector3d xi(1.0, -2.5 - 0.1 * std::cos(a + 0.46), 3.0 + 0.1 * std::sin(a + 0.46));
    const Projection p = round->project(xi);
    expectFrameOrthonormal(p.frame);
    EXPECT_LE(sharp->distance(p.xi_des), max_cut + 1e-9);
    if (i > 0)
      EXPECT_LT((p.frame.e3 - previous_e3).norm(), 0.05) << "e3 jumps at step " << i;
    previous_e3 = p.frame.e3;
    switches += previous_subplane >= 0 && p.subplane != previous_subplane;
    previous_subplane = p.subplane;
  }
  EXPECT_EQ(switches, 1);  // right -> top, once
  // Far from the junctions the paper's projection is unchanged.
  const Vector3d side(0.0, -5.0, 1.5);
  EXPECT_LT((round->project(side).xi_des - sharp->project(side).xi_des).norm(), 1e-12);
}

TEST(TunnelSurface, CentripetalFeedforwardAnticipatesTheFillet)
{
  const SurfacePtr round = makeSurface(paperTunnel(), SurfaceOptions{0.25, 0.25});
  // Climbing the right side at 0.5 m/s, 10 cm below the fillet's start: 0.25 s ahead it is on
  // the fillet, so the feedforward already turns the MAV towards the top.
  const auto* tunnel = static_cast<const TunnelSurface*>(round.get());
  const PlaneSurface& right = tunnel->subplane(TunnelSurface::kRight);
  const double tangent = 0.25 * std::tan(0.5 * std::acos(1.5 / std::hypot(1.5, 3.0)));
  const Vector3d xi = right.pointAt(0.0, 0.5 * std::hypot(1.5, 3.0) - tangent - 0.1);
  const Projection p = round->project(xi);
  const Vector3d v = 0.5 * p.frame.e3;
  const Vector3d a = round->curvatureAcceleration(p, v);
  EXPECT_NEAR(a.norm(), 0.25 / 0.25, 1e-9);  // v^2 / rho
  EXPECT_LT(a.dot(p.frame.e1), 0.0);         // towards the inside of the turn
  // Far from the junction there is no feedforward.
  const Projection q = round->project(right.pointAt(0.0, 0.0));
  EXPECT_EQ(round->curvatureAcceleration(q, 0.5 * q.frame.e3), Vector3d::Zero());
  EXPECT_THROW(makeSurface(paperTunnel(), SurfaceOptions{3.0, 0.25}), std::invalid_argument);
}

namespace
{
// The sub-plane changes while a MAV, seen through 1 cm of position noise (the ground-truth
// localization's), crosses the right-top junction slowly through its corner (on the fillet's
// wedge when it has one): 4 s at 0.1 m/s, sampled at 100 Hz.
int switchesAcrossTheJunction(const SurfaceOptions& options, unsigned seed)
{
  const SurfacePtr t = makeSurface(paperTunnel(), options);
  const auto* tunnel = static_cast<const TunnelSurface*>(t.get());
  const PlaneSurface& right = tunnel->subplane(TunnelSurface::kRight);
  const PlaneSurface& top = tunnel->subplane(TunnelSurface::kTop);
  const double side = std::hypot(1.5, 3.0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  int switches = 0, previous = -1;
  for (int i = 0; i <= 400; ++i)
  {
    // Up the right side to the junction, then along the top: 0.2 m on each side of it.
    const double s = -0.2 + 0.4 * i / 400.0;
    const Vector3d on = s < 0.0 ? right.pointAt(0.0, 0.5 * side + s) : top.pointAt(0.0, -2.5 + s);
    const Vector3d xi = on + Vector3d(noise(rng), noise(rng), noise(rng));
    const int subplane = t->project(xi, previous).subplane;
    switches += previous >= 0 && subplane != previous;
    previous = subplane;
  }
  return switches;
}

}  // namespace

TEST(TunnelSurface, GivenNoiseAtAJunctionWhenCrossingThenTheSubplaneSwitchesOnce)
{
  for (const double rho : {0.0, 0.2})
  {
    SCOPED_TRACE("junction radius " + std::to_string(rho));
    for (unsigned seed = 1; seed <= 5; ++seed)
    {
      // Without hysteresis the frame flips with the noise; with the 5 cm band once.
      EXPECT_GT(switchesAcrossTheJunction(SurfaceOptions{rho, 0.2, 0.0}, seed), 2);
      EXPECT_EQ(switchesAcrossTheJunction(SurfaceOptions{rho, 0.2, 0.05}, seed), 1);
    }
  }
  EXPECT_THROW(makeSurface(paperTunnel(), SurfaceOptions{0.2, 0.2, -0.01}), std::invalid_argument);
}

TEST(TunnelSurface, HysteresisKeepsTheProjectionOnTheFillet)
{
  // On the fillet the reference is the arc's point whichever sub-plane is reported: the band
  // only delays the frame's label, never moves xi_des.
  const SurfacePtr plain = makeSurface(paperTunnel(), SurfaceOptions{0.2, 0.2, 0.0});
  const SurfacePtr banded = makeSurface(paperTunnel(), SurfaceOptions{0.2, 0.2, 0.05});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> y(-2.55, -2.45), z(2.95, 3.05);  // near the corner
  for (int i = 0; i < 500; ++i)
  {
    const Vector3d xi(0.0, y(rng), z(rng));
    for (const int previous : {TunnelSurface::kRight, TunnelSurface::kTop})
      EXPECT_LT((plain->project(xi, previous).xi_des - banded->project(xi, previous).xi_des).norm(),
                1e-12);
  }
}

TEST(SurfaceValidation, MalformedSurfacesAreRefusedWithAReason)
{
  SurfaceSpec s = paperCylinder();
  s.radius_m = -1.0;
  EXPECT_NE(validate(s).find("radius"), std::string::npos);
  EXPECT_THROW(makeSurface(s), std::invalid_argument);
  s = paperCylinder();
  s.point.x() = std::nan("");
  EXPECT_NE(validate(s).find("point"), std::string::npos);

  s = paperPlane();
  s.width1_m = 0.0;
  EXPECT_NE(validate(s).find("width1"), std::string::npos);
  s = paperPlane();
  s.u2 = Vector3d(0.6, 0.0, 0.8);
  EXPECT_NE(validate(s).find("orthogonal"), std::string::npos);
  s = paperPlane();
  s.u1 = Vector3d(2.0, 0.0, 0.0);
  EXPECT_NE(validate(s).find("unit"), std::string::npos);

  s = paperTunnel();
  s.u_axis = Vector3d::UnitZ();
  EXPECT_NE(validate(s).find("horizontal"), std::string::npos);
  s = paperTunnel();
  s.width_top_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(validate(s).find("width_top"), std::string::npos);

  EXPECT_EQ(validate(paperCylinder()), "");
  EXPECT_EQ(validate(paperPlane()), "");
  EXPECT_EQ(validate(paperTunnel()), "");
}
