// The front layer of a facade's depths (front_layer.h): the nearest layer that holds a share of
// the points, whatever lies behind it, and the two smoothing kernels' difference.
#include "surface_teleop/detection/front_layer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace surface_teleop
{
namespace detection
{
namespace
{
// n depths spread evenly over [centre - half_width, centre + half_width].
void addLayer(std::vector<double>* depths, double centre, double half_width, int n)
{
  for (int i = 0; i < n; ++i)
    depths->push_back(centre - half_width + 2.0 * half_width * (i + 0.5) / n);
}

double medianOf(const std::vector<double>& depths, const FrontLayer& layer)
{
  std::vector<double> values;
  for (std::size_t i : layer.members)
    values.push_back(depths[i]);
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

TEST(FrontLayer, IsTheNearestLayerWithAShareNotTheFullestOne)
{
  // A beam 3 m from the sensor (300 points), the goods 1 m behind it (1000 points).
  std::vector<double> depths;
  addLayer(&depths, 3.0, 0.02, 300);
  addLayer(&depths, 4.0, 0.05, 1000);
  for (double weight : {1.0, 2.0})
  {
    const FrontLayer layer = frontLayer(depths, 2.9, 4.2, 0.075, 0.2, weight);
    EXPECT_NEAR(layer.centre, 3.0, 0.0375) << "centre weight " << weight;
    EXPECT_NEAR(medianOf(depths, layer), 3.0, 0.005) << "centre weight " << weight;
    for (std::size_t i : layer.members)
      EXPECT_LT(depths[i], 3.5) << "a point of the back layer in the front one";
  }
  // With a share above the beam's, the goods are the front: their nearest part, where the
  // smoothed histogram first reaches the share.
  const FrontLayer goods = frontLayer(depths, 2.9, 4.2, 0.075, 0.6, 1.0);
  EXPECT_NEAR(medianOf(depths, goods), 4.0, 0.05);
  EXPECT_GT(medianOf(depths, goods), 3.95);
}

TEST(FrontLayer, TwoLayersABandApartAreNotMerged)
{
  // Two equal thin layers 7.5 cm apart (one band): the front one alone, with either kernel.
  std::vector<double> depths;
  addLayer(&depths, 1.0125, 0.005, 200);
  addLayer(&depths, 1.0875, 0.005, 200);
  for (double weight : {1.0, 2.0})
  {
    const FrontLayer layer = frontLayer(depths, 0.9, 1.2, 0.075, 0.3, weight);
    EXPECT_NEAR(medianOf(depths, layer), 1.0125, 0.006) << "centre weight " << weight;
    EXPECT_EQ(layer.members.size(), 200u) << "centre weight " << weight;
  }
}

TEST(FrontLayer, DepthsOutsideTheRangeCountInTheEndBins)
{
  const std::vector<double> depths{-1.0, -1.0, -1.0, 0.5, 5.0};
  const FrontLayer layer = frontLayer(depths, 0.0, 1.0, 0.3, 0.5, 2.0);
  EXPECT_NEAR(layer.centre, 0.05, 1e-9);
  EXPECT_TRUE(layer.members.empty()) << "the clamped depths lie outside the front bin's band";
}

TEST(FrontLayer, NoisyLayersGiveTheFrontWithinAFractionOfTheBand)
{
  std::mt19937 rng(3);
  std::normal_distribution<double> front(2.0, 0.015), back(2.6, 0.03);
  std::vector<double> depths;
  for (int i = 0; i < 400; ++i)
    depths.push_back(front(rng));
  for (int i = 0; i < 1600; ++i)
    depths.push_back(back(rng));
  const FrontLayer layer = frontLayer(depths, 1.8, 2.8, 0.075, 0.3, 2.0);
  EXPECT_NEAR(medianOf(depths, layer), 2.0, 0.005);
}

}  // namespace
}  // namespace detection
}  // namespace surface_teleop
