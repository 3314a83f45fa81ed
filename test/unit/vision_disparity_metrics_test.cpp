// The disparity scores of the depth benchmark (Middlebury conventions), on hand-made maps.
#include "surface_teleop/vision/disparity_metrics.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace surface_teleop
{
namespace vision
{
namespace
{
constexpr float kUnknown = std::numeric_limits<float>::infinity();

// A 10x1 strip: ground truth 20 everywhere but two unknown pixels (inf and 0).
cv::Mat stripTruth()
{
  cv::Mat gt(1, 10, CV_32FC1, cv::Scalar(20.0f));
  gt.at<float>(0, 8) = kUnknown;
  gt.at<float>(0, 9) = 0.0f;
  return gt;
}

TEST(DisparityMetrics, CountsOnlyValidGroundTruthAndMissingAsBad)
{
  // Given 8 pixels with ground truth: 4 exact, 1 off by 1.5 px, 1 off by 3 px, 2 missing,
  // and estimates on the two unknown pixels that must not count
  const cv::Mat gt = stripTruth();
  cv::Mat est(1, 10, CV_32FC1, cv::Scalar(20.0f));
  est.at<float>(0, 4) = 21.5f;
  est.at<float>(0, 5) = 17.0f;
  est.at<float>(0, 6) = -1.0f;
  est.at<float>(0, 7) = -1.0f;
  est.at<float>(0, 8) = 99.0f;
  est.at<float>(0, 9) = 99.0f;
  // When scored
  const DisparityErrors e = evaluateDisparity(est, gt);
  // Then density is over the valid ground truth, bad-N counts the missing pixels, the
  // estimated-only figures do not
  EXPECT_EQ(e.evaluated, 8u);
  EXPECT_EQ(e.estimated, 6u);
  EXPECT_DOUBLE_EQ(e.density, 6.0 / 8.0);
  EXPECT_DOUBLE_EQ(e.bad1, 4.0 / 8.0);  // 1.5 px, 3 px, two missing
  EXPECT_DOUBLE_EQ(e.bad2, 3.0 / 8.0);  // 3 px, two missing
  EXPECT_DOUBLE_EQ(e.bad1_estimated, 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(e.bad2_estimated, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(e.mean_abs_error_px, (1.5 + 3.0) / 6.0);
}

TEST(DisparityMetrics, LeftBandAndMaskAreLeftOut)
{
  const cv::Mat gt = stripTruth();
  cv::Mat est(1, 10, CV_32FC1, cv::Scalar(20.0f));
  est.at<float>(0, 0) = -1.0f;  // missing inside the band
  est.at<float>(0, 1) = -1.0f;
  // Outside the band x < 2 every scored pixel is right
  const DisparityErrors outside = evaluateDisparity(est, gt, cv::Mat(), 2);
  EXPECT_EQ(outside.evaluated, 6u);
  EXPECT_DOUBLE_EQ(outside.density, 1.0);
  EXPECT_DOUBLE_EQ(outside.bad2, 0.0);
  // Over the whole strip the two band pixels are missing
  EXPECT_DOUBLE_EQ(evaluateDisparity(est, gt).bad2, 2.0 / 8.0);
  // A mask keeps only its non-zero pixels
  cv::Mat mask(1, 10, CV_8UC1, cv::Scalar(0));
  mask.at<uint8_t>(0, 0) = 255;
  mask.at<uint8_t>(0, 3) = 255;
  const DisparityErrors masked = evaluateDisparity(est, gt, mask);
  EXPECT_EQ(masked.evaluated, 2u);
  EXPECT_DOUBLE_EQ(masked.density, 0.5);
}

TEST(DisparityMetrics, NoValidGroundTruthGivesZeroesNotNaN)
{
  const cv::Mat gt(4, 4, CV_32FC1, cv::Scalar(kUnknown));
  const cv::Mat est(4, 4, CV_32FC1, cv::Scalar(3.0f));
  const DisparityErrors e = evaluateDisparity(est, gt);
  EXPECT_EQ(e.evaluated, 0u);
  EXPECT_EQ(e.density, 0.0);
  EXPECT_EQ(e.bad2, 0.0);
  EXPECT_EQ(e.bad2_estimated, 0.0);
}

TEST(DisparityMetrics, MismatchedInputsAreRefused)
{
  const cv::Mat gt(4, 4, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_THROW(evaluateDisparity(cv::Mat(4, 5, CV_32FC1), gt), std::invalid_argument);
  EXPECT_THROW(evaluateDisparity(cv::Mat(4, 4, CV_16SC1), gt), std::invalid_argument);
  EXPECT_THROW(evaluateDisparity(gt, gt, cv::Mat(4, 4, CV_32FC1)), std::invalid_argument);
}

}  // namespace
}  // namespace vision
}  // namespace surface_teleop
