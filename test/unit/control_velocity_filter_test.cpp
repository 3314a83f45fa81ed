// Edge velocity filter, paper eqs. (10)-(14), and operator input shaping, eq. (9).
#include "surface_teleop/control/input_shaping.h"
#include "surface_teleop/control/velocity_filter.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace surface_teleop::control;
using Eigen::Vector2d;

namespace
{
// The paper's filter: d_act 0.2 m, k_rep 1, v_max 0.5 m/s, no speed-aware activation, the
// repulsion replacing the operator's normal component, commanded speed only.
VelocityFilterConfig paper()
{
  VelocityFilterConfig c;
  c.braking_time_s = 0.0;
  c.keep_inward_operator_velocity = false;
  c.brake_on_measured_speed = false;
  return c;
}
const VelocityFilterConfig kPaper = paper();
EdgeState topEdge(double distance)
{
  return {"top", distance, Vector2d(0.0, 1.0)};
}
EdgeState rightEdge(double distance)
{
  return {"right", distance, Vector2d(1.0, 0.0)};
}
}  // namespace

TEST(RepulsionVelocity, MatchesEquation14)
{
  EXPECT_DOUBLE_EQ(repulsionVelocity(0.0, kPaper), -0.5);  // -k_rep v_max at the edge
  EXPECT_DOUBLE_EQ(repulsionVelocity(0.05, kPaper), -0.25);
  EXPECT_DOUBLE_EQ(repulsionVelocity(0.1, kPaper), 0.0);    // zero at d_act / 2
  EXPECT_DOUBLE_EQ(repulsionVelocity(-0.3, kPaper), -0.5);  // past the edge: full repulsion
}

TEST(VelocityFilter, GivenFarFromEdgesThenInputUnchanged)
{
  const FilteredVelocity f =
      filterVelocity(Vector2d(0.4, 0.3), {topEdge(0.21), rightEdge(3.0)}, kPaper);
  EXPECT_EQ(f.v_t, Vector2d(0.4, 0.3));
  EXPECT_TRUE(f.active_edges.empty());
}

TEST(VelocityFilter, GivenBetweenHalfAndFullActivationThenOutwardComponentCancelled)
{
  const FilteredVelocity f = filterVelocity(Vector2d(0.3, 0.4), {topEdge(0.15)}, kPaper);
  EXPECT_DOUBLE_EQ(f.v_t.x(), 0.3);  // eq. (12): tangential to the edge kept (slides)
  EXPECT_DOUBLE_EQ(f.v_t.y(), 0.0);  // eq. (13): outward cancelled
  ASSERT_EQ(f.active_edges.size(), 1u);
  EXPECT_EQ(f.active_edges[0], "top");
  // Inward motion in that band is left alone.
  EXPECT_EQ(filterVelocity(Vector2d(0.3, -0.4), {topEdge(0.15)}, kPaper).v_t, Vector2d(0.3, -0.4));
}

TEST(VelocityFilter, GivenInsideHalfActivationThenNormalVelocityPointsInward)
{
  for (double d : {-0.05, 0.0, 0.02, 0.05, 0.099})
  {
    for (double v : {-0.5, -0.1, 0.0, 0.2, 0.5})
    {
      const FilteredVelocity f = filterVelocity(Vector2d(0.2, v), {topEdge(d)}, kPaper);
      EXPECT_LE(f.v_t.y(), repulsionVelocity(d, kPaper) + 1e-12) << "d " << d << " v " << v;
      EXPECT_LT(f.v_t.y(), 0.0 + 1e-12);
      EXPECT_DOUBLE_EQ(f.v_t.x(), 0.2);
    }
  }
  // eq. (13)-(14) hand-worked: 5 cm from the edge the repulsion is -0.25 m/s.
  EXPECT_DOUBLE_EQ(filterVelocity(Vector2d(0.2, 0.5), {topEdge(0.05)}, kPaper).v_t.y(), -0.25);
}

TEST(VelocityFilter, GivenOperatorPushingInwardHarderThanRepulsionThenOperatorKept)
{
  VelocityFilterConfig extension = kPaper;
  extension.keep_inward_operator_velocity = true;
  EXPECT_DOUBLE_EQ(filterVelocity(Vector2d(0.0, -0.5), {topEdge(0.05)}, extension).v_t.y(), -0.5);
  // The paper's law replaces it with the repulsion (-0.25 m/s at 5 cm).
  EXPECT_DOUBLE_EQ(filterVelocity(Vector2d(0.0, -0.5), {topEdge(0.05)}, kPaper).v_t.y(), -0.25);
}

TEST(VelocityFilter, GivenMeasuredOutwardSpeedThenTheFenceActsWhereTheMavWillBe)
{
  // Zero stick, 0.25 m from the edge (beyond d_act), a gust carrying the MAV out at 0.5 m/s:
  // after braking_time_s (0.6 s) it would be 5 cm past the edge, so the full repulsion applies.
  VelocityFilterConfig c;
  const Vector2d gust(0.0, 0.5);
  const FilteredVelocity braked = filterVelocity(Vector2d::Zero(), {topEdge(0.25)}, c, gust);
  EXPECT_DOUBLE_EQ(braked.v_t.y(), -0.5);
  EXPECT_EQ(braked.active_edges.size(), 1u);
  // Commanded speed only: nothing to filter at zero stick.
  c.brake_on_measured_speed = false;
  EXPECT_EQ(filterVelocity(Vector2d::Zero(), {topEdge(0.25)}, c, gust).v_t, Vector2d::Zero());
  // An inward measured speed changes nothing.
  c.brake_on_measured_speed = true;
  EXPECT_EQ(filterVelocity(Vector2d::Zero(), {topEdge(0.25)}, c, -gust).v_t, Vector2d::Zero());
}

TEST(VelocityFilter, GivenAGustOutwardAtZeroStickThenMeasuredSpeedBrakingKeepsTheMavCloser)
{
  // Closed loop along the normal of one edge in tele-operation at zero stick: the velocity loop
  // of eq. (16), a = K_d (v_des - v) + gust, the filter giving v_des, the gust a 1-cosine
  // peaking at 0.6 m/s^2 for 2.5 s outward (a 2 m/s gust on top of the 0.5 m/s draft, on the
  // drag of the simulated M100), starting 25 cm inside the edge. The attitude lag is a
  // first-order 0.25 s response of the commanded acceleration.
  const auto max_excursion = [](bool measured)
  {
    VelocityFilterConfig c;
    c.brake_on_measured_speed = measured;
    const double kd = 2.8, dt = 0.01, tau = 0.25;
    double x = -0.25, v = 0.0, a = 0.0, worst = -1e9;  // x: position beyond the edge (m)
    for (int i = 0; i < 800; ++i)
    {
      const double t = i * dt;
      const double gust = t < 2.5 ? 0.3 * (1.0 - std::cos(2.0 * M_PI * t / 2.5)) : 0.0;
      const FilteredVelocity f =
          filterVelocity(Vector2d::Zero(), {rightEdge(-x)}, c, Vector2d(v, 0.0));
      a += dt / tau * (kd * (f.v_t.x() - v) - a);
      v += (a + gust) * dt;
      x += v * dt;
      worst = std::max(worst, x);
    }
    return worst;
  };
  const double with_measured = max_excursion(true);
  const double commanded_only = max_excursion(false);
  EXPECT_LT(with_measured, commanded_only - 0.05);
  EXPECT_LT(with_measured, 0.0);  // it stays inside the edge
}

TEST(VelocityFilter, GivenCornerThenBothOutwardComponentsCancelledAndSlidingKept)
{
  const FilteredVelocity corner =
      filterVelocity(Vector2d(0.5, 0.5), {topEdge(0.15), rightEdge(0.18)}, kPaper);
  EXPECT_EQ(corner.v_t, Vector2d(0.0, 0.0));
  EXPECT_EQ(corner.active_edges.size(), 2u);
  const FilteredVelocity slide =
      filterVelocity(Vector2d(-0.5, 0.5), {topEdge(0.15), rightEdge(0.18)}, kPaper);
  EXPECT_EQ(slide.v_t, Vector2d(-0.5, 0.0));
}

TEST(VelocityFilter, GivenFastOutwardCommandThenCancelledFromItsBrakingDistance)
{
  VelocityFilterConfig c;  // braking_time_s 0.6: at 0.5 m/s the filter acts from 0.3 m
  EXPECT_EQ(filterVelocity(Vector2d(0.2, 0.5), {topEdge(0.28)}, c).v_t, Vector2d(0.2, 0.0));
  EXPECT_EQ(filterVelocity(Vector2d(0.2, 0.5), {topEdge(0.31)}, c).v_t, Vector2d(0.2, 0.5));
  // A slow command is left alone until d_act, as in the paper.
  EXPECT_EQ(filterVelocity(Vector2d(0.0, 0.1), {topEdge(0.25)}, c).v_t, Vector2d(0.0, 0.1));
  // The paper's filter lets the fast command through at 0.28 m.
  EXPECT_EQ(filterVelocity(Vector2d(0.2, 0.5), {topEdge(0.28)}, kPaper).v_t, Vector2d(0.2, 0.5));
}

TEST(InputShaping, SaturatesAndDeadZonesEachComponent)
{
  const InputShapingConfig c;  // v_min 0.05, v_max 0.5
  EXPECT_EQ(shapeComponent(0.01, c.min_speed_mps, c.max_speed_mps), 0.0);
  EXPECT_EQ(shapeComponent(-0.049, c.min_speed_mps, c.max_speed_mps), 0.0);
  EXPECT_EQ(shapeComponent(0.3, c.min_speed_mps, c.max_speed_mps), 0.3);
  EXPECT_EQ(shapeComponent(2.0, c.min_speed_mps, c.max_speed_mps), 0.5);
  EXPECT_EQ(shapeComponent(-2.0, c.min_speed_mps, c.max_speed_mps), -0.5);
  EXPECT_EQ(shapeComponent(std::nan(""), c.min_speed_mps, c.max_speed_mps), 0.0);
  const Vector2d v = shapeTangentialVelocity(Vector2d(0.9, 0.02), c);
  EXPECT_EQ(v, Vector2d(0.5, 0.0));  // |v_i| in {0} U [v_min, v_max], eq. (9)
  EXPECT_EQ(shapeYawRate(-3.0, c), -0.5);
}

TEST(InputShaping, GivenAStickReversalThenTheVelocityTurnsAtTheSlewLimit)
{
  InputShapingConfig c;  // 0.5 m/s^2
  const double dt = 0.01;
  Vector2d v(0.5, 0.0);
  const Vector2d reversed(-0.5, 0.3);
  int steps = 0;
  while (v != reversed && steps < 1000)
  {
    const Vector2d next = slewTangentialVelocity(v, reversed, dt, c);
    EXPECT_LE((next - v).norm(), 0.5 * dt + 1e-12);  // never faster than the limit
    v = next;
    ++steps;
  }
  // |(-1.0, 0.3)| = 1.044 m/s of change at 0.5 m/s^2: 2.09 s, reached exactly.
  EXPECT_EQ(v, reversed);
  EXPECT_NEAR(steps * dt, (reversed - Vector2d(0.5, 0.0)).norm() / 0.5, 0.011);
  // 0 is the paper's step; a bad step or state gives the target, never a NaN.
  c.max_acceleration_mps2 = 0.0;
  EXPECT_EQ(slewTangentialVelocity(Vector2d(0.5, 0.0), reversed, dt, c), reversed);
  c.max_acceleration_mps2 = 0.5;
  EXPECT_EQ(slewTangentialVelocity(Vector2d(0.5, 0.0), reversed, -1.0, c), reversed);
  EXPECT_EQ(slewTangentialVelocity(Vector2d(std::nan(""), 0.0), reversed, dt, c), reversed);
}

TEST(VelocityFilter, GivenTheFenceBrakingThenAtOnceAndGivenItsReleaseThenAtTheSlewLimit)
{
  const VelocityFilterConfig c;      // the defaults: cancelled from 0.3 m at 0.5 m/s
  const InputShapingConfig shaping;  // 0.5 m/s^2
  const double dt = 0.01;
  const Vector2d push(0.5, 0.5);  // into the top-right corner
  // Inside both activation zones: both outward components cancelled, and at once.
  const std::vector<EdgeState> corner = {rightEdge(0.25), topEdge(0.25)};
  const FilteredVelocity braked = filterVelocity(push, corner, c);
  ASSERT_EQ(braked.active_edges.size(), 2u);
  EXPECT_EQ(slewFencedVelocity(push, braked, corner, dt, shaping), braked.v_t);
  // Drifted out of the right edge's zone: its outward push comes back at 0.5 m/s^2, not as a
  // 0.5 m/s step, while the top edge keeps its component cancelled.
  const std::vector<EdgeState> released = {rightEdge(0.5), topEdge(0.25)};
  const FilteredVelocity fenced = filterVelocity(push, released, c);
  ASSERT_EQ(fenced.v_t, Vector2d(0.5, 0.0));
  Vector2d v = braked.v_t;
  for (int k = 0; k < 50; ++k)
    v = slewFencedVelocity(v, fenced, released, dt, shaping);
  EXPECT_NEAR(v.x(), 0.25, 1e-9);  // half a second at 0.5 m/s^2
  EXPECT_EQ(v.y(), 0.0);
  // Never more outward than the fence along an active edge, whatever the previous reference.
  const Vector2d outward(0.5, 0.5);
  EXPECT_LE(slewFencedVelocity(outward, braked, corner, dt, shaping).x(), braked.v_t.x());
  EXPECT_LE(slewFencedVelocity(outward, braked, corner, dt, shaping).y(), braked.v_t.y());
}

TEST(FilterConfig, InvalidValuesAreNamed)
{
  VelocityFilterConfig c;
  c.repulsion_gain = 1.5;
  EXPECT_NE(validate(c).find("repulsion_gain"), std::string::npos);
  c = VelocityFilterConfig();
  c.activation_distance_m = 0.0;
  EXPECT_NE(validate(c).find("activation_distance_m"), std::string::npos);
  InputShapingConfig s;
  s.min_speed_mps = 0.6;
  EXPECT_NE(validate(s).find("min_speed_mps"), std::string::npos);
  s = InputShapingConfig();
  s.max_acceleration_mps2 = -1.0;
  EXPECT_NE(validate(s).find("max_acceleration_mps2"), std::string::npos);
  EXPECT_EQ(validate(VelocityFilterConfig()), "");
  EXPECT_EQ(validate(InputShapingConfig()), "");
}
