// Loaders of the real pairs with ground truth (Aloe from opencv-doc, Motorcycle from
// python3-skimage) and the matcher on them. The tests on a pair skip, saying how to get it,
// when its files are absent.
#include "surface_teleop/vision/disparity_metrics.h"
#include "surface_teleop/vision/elas_matcher.h"
#include "surface_teleop/vision/stereo_datasets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace surface_teleop
{
namespace vision
{
namespace
{
constexpr float kUnknown = std::numeric_limits<float>::infinity();

double unknownShare(const cv::Mat& ground_truth)
{
  int unknown = 0;
  for (int v = 0; v < ground_truth.rows; ++v)
  {
    for (int u = 0; u < ground_truth.cols; ++u)
    {
      unknown += !std::isfinite(ground_truth.at<float>(v, u));
    }
  }
  return static_cast<double>(unknown) / ground_truth.total();
}

TEST(StereoDatasets, DownscalingAveragesBlocksAndDropsDepthEdges)
{
  // Given a 4x2 pair whose ground truth has a smooth 2x2 block (10, 10, 11, 11 full-size px),
  // and a block across a depth edge (10 and 40)
  StereoDataset full;
  full.name = "Toy 4x2";
  full.left = cv::Mat(2, 4, CV_8UC1, cv::Scalar(100));
  full.right = full.left.clone();
  full.ground_truth = (cv::Mat_<float>(2, 4) << 10, 10, 10, 40, 11, 11, 10, 40);
  // When halved
  const StereoDataset half = downscaleDataset(full, 2);
  // Then the smooth block has its mean in half-size pixels, the edge block is unknown
  ASSERT_EQ(half.ground_truth.size(), cv::Size(2, 1));
  EXPECT_FLOAT_EQ(half.ground_truth.at<float>(0, 0), 10.5f / 2.0f);
  EXPECT_FALSE(std::isfinite(half.ground_truth.at<float>(0, 1)));
  EXPECT_EQ(half.left.size(), cv::Size(2, 1));
  EXPECT_EQ(half.name, "Toy 2x1");
  // numDisparities covers the maximum (5.25 px) rounded up to 16
  EXPECT_EQ(half.num_disparities, 16);
}

TEST(StereoDatasets, UnknownPixelsStayUnknownWhenDownscaled)
{
  StereoDataset full;
  full.name = "Toy 2x2";
  full.left = cv::Mat(2, 2, CV_8UC1, cv::Scalar(0));
  full.right = full.left.clone();
  full.ground_truth = (cv::Mat_<float>(2, 2) << 10, 10, 10, kUnknown);
  EXPECT_FALSE(std::isfinite(downscaleDataset(full, 2).ground_truth.at<float>(0, 0)));
  EXPECT_THROW(downscaleDataset(full, 0), std::invalid_argument);
}

TEST(StereoDatasets, MissingFilesAreReportedWithHowToGetThem)
{
  StereoDataset data;
  std::string why;
  EXPECT_FALSE(loadAloe("/nonexistent", 1, &data, &why));
  EXPECT_NE(why.find("fetch_aloe.sh"), std::string::npos) << why;
  EXPECT_FALSE(loadMotorcycle("/nonexistent", 1, &data, &why));
  EXPECT_NE(why.find("python3-skimage"), std::string::npos) << why;
  EXPECT_THROW(readNpzFloat2d("/nonexistent/x.npz"), std::runtime_error);
}

TEST(StereoDatasets, AloeLoadsAtFullAndHalfSize)
{
  StereoDataset full;
  std::string why;
  if (!loadAloe(aloeDataDirectory(), 1, &full, &why))
  {
    GTEST_SKIP() << why;
  }
  // Middlebury 2006 Aloe at full size: 1282x1110, gray, disparities 43..211 px
  EXPECT_EQ(full.left.size(), cv::Size(1282, 1110));
  EXPECT_EQ(full.right.size(), full.left.size());
  EXPECT_EQ(full.left.type(), CV_8UC1);
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(full.ground_truth, &lo, &hi, nullptr, nullptr, full.ground_truth < 1e6f);
  EXPECT_GE(lo, 40.0);
  EXPECT_LE(hi, 212.0);
  EXPECT_EQ(full.num_disparities, 224);
  // 0 in the PNG is unknown (occlusions): a few percent
  EXPECT_GT(unknownShare(full.ground_truth), 0.01);
  EXPECT_LT(unknownShare(full.ground_truth), 0.10);

  StereoDataset half;
  ASSERT_TRUE(loadAloe(aloeDataDirectory(), 2, &half, &why)) << why;
  EXPECT_EQ(half.left.size(), cv::Size(641, 555));
  EXPECT_EQ(half.num_disparities, 112);
  EXPECT_EQ(half.name, "Aloe 641x555");
}

TEST(StereoDatasets, GroundTruthScaleOfAloeIsOneGrayLevelPerPixel)
{
  StereoDataset half;
  std::string why;
  if (!loadAloe(aloeDataDirectory(), 2, &half, &why))
  {
    GTEST_SKIP() << why;
  }
  // Given the right image warped by the ground truth, it matches the left one far better at
  // the loader's scale than at a scale 10 % off (a wrong disparity scale would show here)
  auto warp_error = [&](double scale)
  {
    double sum = 0.0;
    int n = 0;
    for (int v = 0; v < half.left.rows; ++v)
    {
      for (int u = 0; u < half.left.cols; ++u)
      {
        const float d = half.ground_truth.at<float>(v, u);
        const int ur = static_cast<int>(std::lround(u - scale * d));
        if (std::isfinite(d) && ur >= 0)
        {
          sum += std::abs(half.left.at<uint8_t>(v, u) - half.right.at<uint8_t>(v, ur));
          ++n;
        }
      }
    }
    return sum / n;
  };
  const double right_scale = warp_error(1.0);
  EXPECT_LT(right_scale, 0.6 * warp_error(0.9));
  EXPECT_LT(right_scale, 0.6 * warp_error(1.1));
}

TEST(StereoDatasets, RoboticsPresetIsAccurateOnAloe)
{
  StereoDataset half;
  std::string why;
  if (!loadAloe(aloeDataDirectory(), 2, &half, &why))
  {
    GTEST_SKIP() << why;
  }
  // When the half-size Aloe pair is matched with the on-board preset
  ElasConfig config = ElasConfig::fromPreset(ElasPreset::kRobotics);
  config.disp_max_px = half.num_disparities - 1;
  ElasMatcher matcher(config);
  const DisparityErrors e =
      evaluateDisparity(matcher.match(half.left, half.right), half.ground_truth);
  // Then most pixels have a disparity and few of those are off by more than 2 px
  EXPECT_GT(e.density, 0.75);
  EXPECT_LT(e.bad2_estimated, 0.03);
}

TEST(StereoDatasets, MotorcycleLoadsAndIsMatched)
{
  StereoDataset full;
  std::string why;
  if (!loadMotorcycle(skimageDataDirectory(), 1, &full, &why))
  {
    GTEST_SKIP() << why;
  }
  EXPECT_EQ(full.left.size(), cv::Size(741, 500));
  EXPECT_EQ(full.num_disparities, 64);
  ElasConfig config = ElasConfig::fromPreset(ElasPreset::kRobotics);
  config.disp_max_px = full.num_disparities - 1;
  ElasMatcher matcher(config);
  const DisparityErrors e =
      evaluateDisparity(matcher.match(full.left, full.right), full.ground_truth);
  EXPECT_GT(e.density, 0.8);
  EXPECT_LT(e.bad2_estimated, 0.06);
}

// The scores of one preset on one pair, at the dataset's own search range.
DisparityErrors scoreOf(const StereoDataset& data, ElasPreset preset)
{
  ElasConfig config = ElasConfig::fromPreset(preset);
  config.disp_max_px = data.num_disparities - 1;
  ElasMatcher matcher(config);
  return evaluateDisparity(matcher.match(data.left, data.right), data.ground_truth);
}

// Regression bounds of the presets on the real pairs, over valid ground-truth pixels, set
// about 1 point (density, bad-2) and 0.5 point (bad-2 of the estimated pixels) from the
// figures measured when they were set (doc/stereo_depth.md); OpenCV's SGBM with the same
// numDisparities gets density 86.5 / 88.2 % and bad-2 18.8 / 16.8 % on Motorcycle (full /
// half), 72.0 / 72.7 % and 30.0 / 29.4 % on Aloe.
struct Bounds
{
  int factor;
  double min_density, max_bad2, max_bad2_estimated;
};

TEST(StereoDatasets, RoboticsPresetScoresOnMotorcycleHold)
{
  // measured: full 90.4 % / 13.5 % / 4.29 %, half 92.0 % / 11.4 % / 3.73 %
  for (const Bounds& b : {Bounds{1, 0.89, 0.145, 0.048}, Bounds{2, 0.91, 0.125, 0.042}})
  {
    StereoDataset data;
    std::string why;
    if (!loadMotorcycle(skimageDataDirectory(), b.factor, &data, &why))
    {
      GTEST_SKIP() << why;
    }
    const DisparityErrors e = scoreOf(data, ElasPreset::kRobotics);
    EXPECT_GT(e.density, b.min_density) << data.name;
    EXPECT_LT(e.bad2, b.max_bad2) << data.name;
    EXPECT_LT(e.bad2_estimated, b.max_bad2_estimated) << data.name;
  }
}

TEST(StereoDatasets, RoboticsPresetScoresOnAloeHold)
{
  // measured: full 81.4 % / 20.8 % / 2.75 %, half 85.4 % / 15.8 % / 1.38 %
  for (const Bounds& b : {Bounds{1, 0.80, 0.22, 0.032}, Bounds{2, 0.84, 0.17, 0.019}})
  {
    StereoDataset data;
    std::string why;
    if (!loadAloe(aloeDataDirectory(), b.factor, &data, &why))
    {
      GTEST_SKIP() << why;
    }
    const DisparityErrors e = scoreOf(data, ElasPreset::kRobotics);
    EXPECT_GT(e.density, b.min_density) << data.name;
    EXPECT_LT(e.bad2, b.max_bad2) << data.name;
    EXPECT_LT(e.bad2_estimated, b.max_bad2_estimated) << data.name;
  }
}

TEST(StereoDatasets, MiddleburyPresetScoresHold)
{
  // Every pixel filled; measured bad-2 7.6 % (Motorcycle) and 8.2 % (Aloe) at full size.
  StereoDataset data;
  std::string why;
  if (!loadMotorcycle(skimageDataDirectory(), 1, &data, &why))
  {
    GTEST_SKIP() << why;
  }
  DisparityErrors e = scoreOf(data, ElasPreset::kMiddlebury);
  EXPECT_EQ(e.density, 1.0);
  EXPECT_LT(e.bad2, 0.086);
  if (!loadAloe(aloeDataDirectory(), 1, &data, &why))
  {
    GTEST_SKIP() << why;
  }
  e = scoreOf(data, ElasPreset::kMiddlebury);
  EXPECT_EQ(e.density, 1.0);
  EXPECT_LT(e.bad2, 0.092);
}

}  // namespace
}  // namespace vision
}  // namespace surface_teleop
