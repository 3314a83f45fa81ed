// The tunnel's plane transitions are counted once per crossing, however much the active
// sub-plane flickers at the junction.
#include "surface_teleop/evaluation/crossing_counter.h"

#include <gtest/gtest.h>

#include <random>

namespace surface_teleop
{
namespace evaluation
{
namespace
{
constexpr double kDt = 0.01;  // the ground truth's 100 Hz

// Appends `duration_s` of samples on `subplane`.
void hold(std::vector<double>* t, std::vector<int>* s, int subplane, double duration_s)
{
  const double start = t->empty() ? 0.0 : t->back() + kDt;
  for (double dt = 0.0; dt < duration_s - 1e-9; dt += kDt)
  {
    t->push_back(start + dt);
    s->push_back(subplane);
  }
}

// Appends a junction where the sub-plane flips at random between `from` and `to` for
// `duration_s` (noise on a tie).
void flicker(std::vector<double>* t, std::vector<int>* s, int from, int to, double duration_s,
             std::mt19937* rng)
{
  std::bernoulli_distribution coin(0.5);
  const double start = t->back() + kDt;
  for (double dt = 0.0; dt < duration_s; dt += kDt)
  {
    t->push_back(start + dt);
    s->push_back(coin(*rng) ? from : to);
  }
}

TEST(EvaluationCrossingCounter, CountsAFlickeringJunctionOnce)
{
  // Given: right side, 0.8 s of flicker at the junction, then the top; and back.
  std::mt19937 rng(7);
  std::vector<double> t;
  std::vector<int> s;
  hold(&t, &s, 0, 5.0);
  flicker(&t, &s, 0, 1, 0.8, &rng);
  const double junction_s = 5.0;
  hold(&t, &s, 1, 5.0);
  flicker(&t, &s, 1, 0, 0.5, &rng);
  hold(&t, &s, 0, 3.0);
  int raw_switches = 0;
  for (size_t i = 1; i < s.size(); ++i)
    raw_switches += s[i] != s[i - 1];
  ASSERT_GT(raw_switches, 20);
  // When
  const std::vector<Crossing> crossings = countCrossings(t, s);
  // Then: two crossings, the first starting where the flicker began.
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_EQ(crossings[0].from, 0);
  EXPECT_EQ(crossings[0].to, 1);
  EXPECT_NEAR(crossings[0].start_s, junction_s, 0.05);
  EXPECT_GE(crossings[0].confirmed_s - crossings[0].start_s, 1.0 - 1e-9);
  EXPECT_EQ(crossings[1].from, 1);
  EXPECT_EQ(crossings[1].to, 0);
}

TEST(EvaluationCrossingCounter, AVisitThatReturnsIsNoCrossing)
{
  std::vector<double> t;
  std::vector<int> s;
  hold(&t, &s, 1, 3.0);
  hold(&t, &s, 2, 0.6);  // touches the left side, turns back
  hold(&t, &s, 1, 3.0);
  EXPECT_TRUE(countCrossings(t, s).empty());
}

TEST(EvaluationCrossingCounter, CountsEachPlaneOfAFullPassAndIgnoresNoSubplane)
{
  // Over the whole section: right, top, left, with samples before the surface is reached.
  std::vector<double> t;
  std::vector<int> s;
  hold(&t, &s, -1, 2.0);
  hold(&t, &s, 0, 4.0);
  hold(&t, &s, 1, 4.0);
  hold(&t, &s, 2, 4.0);
  const std::vector<Crossing> crossings = countCrossings(t, s);
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_NEAR(crossings[0].start_s, 6.0, 1e-6);
  EXPECT_NEAR(crossings[1].start_s, 10.0, 1e-6);
  EXPECT_EQ(crossings[1].to, 2);
}

TEST(EvaluationCrossingCounter, StreamingGivesTheSameCrossingsAsTheSeries)
{
  std::mt19937 rng(3);
  std::vector<double> t;
  std::vector<int> s;
  hold(&t, &s, 0, 2.0);
  flicker(&t, &s, 0, 1, 0.3, &rng);
  hold(&t, &s, 1, 2.0);
  CrossingCounter counter;
  int confirmed = 0;
  for (size_t i = 0; i < t.size(); ++i)
    confirmed += counter.add(t[i], s[i]).has_value();
  EXPECT_EQ(confirmed, 1);
  EXPECT_EQ(counter.crossings().size(), countCrossings(t, s).size());
  EXPECT_THROW(CrossingCounter(CrossingCounter::Config{-1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace evaluation
}  // namespace surface_teleop
