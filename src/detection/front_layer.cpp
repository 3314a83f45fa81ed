#include "surface_teleop/detection/front_layer.h"

#include <algorithm>
#include <cmath>

namespace surface_teleop
{
namespace detection
{
FrontLayer frontLayer(const std::vector<double>& depths, double lo, double hi, double band_m,
                      double min_share, double centre_weight)
{
  const double bin_m = band_m / 3.0;
  const auto bins = static_cast<std::size_t>(std::floor((hi - lo) / bin_m)) + 1;
  std::vector<double> counts(bins, 0.0);
  for (double depth : depths)
    counts[std::min(bins - 1, static_cast<std::size_t>(std::max(0.0, (depth - lo) / bin_m)))] +=
        1.0;
  std::vector<double> smooth(bins, 0.0);
  for (std::size_t i = 0; i < bins; ++i)
    smooth[i] = centre_weight * counts[i] + (i > 0 ? counts[i - 1] : 0.0) +
                (i + 1 < bins ? counts[i + 1] : 0.0);
  const double peak = *std::max_element(smooth.begin(), smooth.end());
  std::size_t front = 0;
  while (front < bins && smooth[front] < min_share * peak)
    ++front;
  while (front + 1 < bins && smooth[front + 1] > smooth[front])
    ++front;
  FrontLayer layer;
  layer.centre = lo + (static_cast<double>(front) + 0.5) * bin_m;
  for (std::size_t i = 0; i < depths.size(); ++i)
  {
    if (std::abs(depths[i] - layer.centre) <= 0.5 * band_m)
      layer.members.push_back(i);
  }
  return layer;
}

}  // namespace detection
}  // namespace surface_teleop
