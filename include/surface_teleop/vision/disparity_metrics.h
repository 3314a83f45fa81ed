// Scores of a disparity map against ground truth, with the Middlebury conventions: only pixels
// with a valid ground truth (finite, > 0, and non-zero in the mask when one is given) count, and
// density is the share of them that have an estimate. Pure functions, thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>

namespace surface_teleop
{
namespace vision
{
struct DisparityErrors
{
  // Ground-truth-valid pixels scored, and those of them with an estimate (d >= 0).
  size_t evaluated = 0;
  size_t estimated = 0;
  // estimated / evaluated.
  double density = 0.0;
  // Over every scored pixel, a missing estimate counting as bad: share off by > 1 / 2 px.
  double bad1 = 0.0;
  double bad2 = 0.0;
  // Over the scored pixels with an estimate only (what a user who trusts the valid pixels gets).
  double bad1_estimated = 0.0;
  double bad2_estimated = 0.0;
  double mean_abs_error_px = 0.0;  // over the scored pixels with an estimate
};

// estimate and ground_truth CV_32FC1 of one size (ground truth <= 0 or non-finite: unknown),
// mask empty or CV_8UC1 of that size. Pixels left of min_u_px are not scored (min_u_px =
// numDisparities leaves out the left band whose partner may lie outside the right image).
// Throws std::invalid_argument on mismatched inputs.
DisparityErrors evaluateDisparity(const cv::Mat& estimate, const cv::Mat& ground_truth,
                                  const cv::Mat& mask = cv::Mat(), int min_u_px = 0);

}  // namespace vision
}  // namespace surface_teleop
