#include "surface_teleop/vision/disparity_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surface_teleop
{
namespace vision
{
DisparityErrors evaluateDisparity(const cv::Mat& estimate, const cv::Mat& ground_truth,
                                  const cv::Mat& mask, int min_u_px)
{
  if (estimate.size() != ground_truth.size() || estimate.type() != CV_32FC1 ||
      ground_truth.type() != CV_32FC1 ||
      (!mask.empty() && (mask.size() != estimate.size() || mask.type() != CV_8UC1)))
  {
    throw std::invalid_argument(
        "evaluateDisparity: estimate and ground truth must be CV_32FC1 maps of one size, the "
        "mask empty or CV_8UC1 of that size");
  }
  DisparityErrors e;
  size_t bad1 = 0;
  size_t bad2 = 0;
  double abs_sum = 0.0;
  for (int v = 0; v < estimate.rows; ++v)
  {
    const float* est = estimate.ptr<float>(v);
    const float* gt = ground_truth.ptr<float>(v);
    const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(v);
    for (int u = std::max(0, min_u_px); u < estimate.cols; ++u)
    {
      if (!std::isfinite(gt[u]) || gt[u] <= 0.0f || (m && m[u] == 0))
      {
        continue;
      }
      ++e.evaluated;
      // The matcher's convention (kInvalidDisparity): a valid disparity is >= 0.
      if (!(est[u] >= 0.0f) || !std::isfinite(est[u]))
      {
        continue;
      }
      ++e.estimated;
      const double err = std::abs(static_cast<double>(est[u]) - gt[u]);
      bad1 += err > 1.0;
      bad2 += err > 2.0;
      abs_sum += err;
    }
  }
  if (e.evaluated > 0)
  {
    const double n = static_cast<double>(e.evaluated);
    const size_t missing = e.evaluated - e.estimated;
    e.density = static_cast<double>(e.estimated) / n;
    e.bad1 = static_cast<double>(bad1 + missing) / n;
    e.bad2 = static_cast<double>(bad2 + missing) / n;
  }
  if (e.estimated > 0)
  {
    const double n = static_cast<double>(e.estimated);
    e.bad1_estimated = static_cast<double>(bad1) / n;
    e.bad2_estimated = static_cast<double>(bad2) / n;
    e.mean_abs_error_px = abs_sum / n;
  }
  return e;
}

}  // namespace vision
}  // namespace surface_teleop
