// The ELAS-style matcher on synthetic rectified pairs with exact ground truth.
#include "surface_teleop/vision/elas_matcher.h"
#include "surface_teleop/vision/synthetic_stereo.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace surface_teleop
{
namespace vision
{
namespace
{
// A 400x300 version of the on-board camera (100 deg, 27 cm): fx = 168 px.
StereoCameraConfig testCamera()
{
  return StereoCamera::fromHorizontalFov(400, 300, 100.0 * M_PI / 180.0, 0.27).config();
}

SyntheticSceneConfig wallOnly(double depth_m, double slant_rad)
{
  SyntheticSceneConfig scene = wallAndBoxScene(testCamera(), depth_m, slant_rad, 1.0);
  scene.boxes.clear();
  scene.noise_stddev = 1.0;
  return scene;
}

// Pixels whose partner is inside the right image: the left band of width disp_max is not.
cv::Mat visibleMask(const SyntheticStereoPair& pair)
{
  cv::Mat mask(pair.left.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < mask.rows; ++v)
  {
    for (int u = 0; u < mask.cols; ++u)
    {
      const float d = pair.disparity_left.at<float>(v, u);
      mask.at<uint8_t>(v, u) =
          std::isfinite(d) && u - d >= 2.0f && pair.occluded_left.at<uint8_t>(v, u) == 0 ? 255 : 0;
    }
  }
  return mask;
}

std::string expectThrowMessage(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const std::invalid_argument& e)
  {
    return e.what();
  }
  return "";
}

TEST(ElasMatcher, FrontoParallelWallIsRecoveredWithinOnePixel)
{
  // Given a textured wall at 2 m (disparity 22.7 px)
  const SyntheticStereoPair pair = renderSyntheticPair(wallOnly(2.0, 0.0));
  for (ElasPreset preset : {ElasPreset::kRobotics, ElasPreset::kMiddlebury})
  {
    // When it is matched
    ElasMatcher matcher(ElasConfig::fromPreset(preset));
    const cv::Mat disparity = matcher.match(pair.left, pair.right);
    // Then nearly every visible pixel has a disparity within 1 px of the truth
    const DisparityErrors e = evaluateDisparity(disparity, pair.disparity_left, visibleMask(pair));
    EXPECT_LT(e.bad1, 0.03) << "preset " << static_cast<int>(preset);
    EXPECT_LT(e.mean_abs_error_px, 0.25);
    EXPECT_GT(matcher.supportPoints().size(), 20u);
  }
}

TEST(ElasMatcher, SlantedPlaneComesOutPlanar)
{
  // Given a wall turned by 35 deg (disparity varies by ~10 px across the image)
  const SyntheticStereoPair pair = renderSyntheticPair(wallOnly(2.5, 35.0 * M_PI / 180.0));
  ElasMatcher matcher(ElasConfig::fromPreset(ElasPreset::kRobotics));
  const cv::Mat disparity = matcher.match(pair.left, pair.right);
  const cv::Mat mask = visibleMask(pair);
  // When a plane d = a u + b v + c is fitted to the estimated disparities
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  int n = 0;
  for (int v = 0; v < disparity.rows; ++v)
  {
    for (int u = 0; u < disparity.cols; ++u)
    {
      const float d = disparity.at<float>(v, u);
      if (mask.at<uint8_t>(v, u) && isValidDisparity(d))
      {
        const Eigen::Vector3d x(u, v, 1.0);
        ata += x * x.transpose();
        atb += x * d;
        ++n;
      }
    }
  }
  ASSERT_GT(n, static_cast<int>(0.8 * disparity.total()));
  const Eigen::Vector3d plane = ata.ldlt().solve(atb);
  double residual2 = 0.0;
  double truth_error2 = 0.0;
  for (int v = 0; v < disparity.rows; ++v)
  {
    for (int u = 0; u < disparity.cols; ++u)
    {
      const float d = disparity.at<float>(v, u);
      if (mask.at<uint8_t>(v, u) && isValidDisparity(d))
      {
        const double fit = plane.dot(Eigen::Vector3d(u, v, 1.0));
        residual2 += (d - fit) * (d - fit);
        truth_error2 += std::pow(fit - pair.disparity_left.at<float>(v, u), 2);
      }
    }
  }
  // Then the estimate is planar (sub-pixel RMS residual) and the fitted plane is the true one
  EXPECT_LT(std::sqrt(residual2 / n), 0.25);
  EXPECT_LT(std::sqrt(truth_error2 / n), 0.2);
}

TEST(ElasMatcher, RoboticsPresetLeavesTheOccludedBandInvalid)
{
  // Given a box at 1.2 m in front of a wall at 3 m: the wall band left of the box is hidden
  // from the right camera (~23 px wide, 60 px tall)
  SyntheticSceneConfig scene = wallAndBoxScene(testCamera(), 3.0, 0.0, 1.2);
  scene.noise_stddev = 1.0;
  const SyntheticStereoPair pair = renderSyntheticPair(scene);
  const int occluded = cv::countNonZero(pair.occluded_left);
  ASSERT_GT(occluded, 1000);
  // When matched with the robotics preset
  ElasMatcher matcher(ElasConfig::fromPreset(ElasPreset::kRobotics));
  const cv::Mat disparity = matcher.match(pair.left, pair.right);
  // Then the left-right check leaves the band invalid, and the rest is right
  int left_valid = 0;
  for (int v = 0; v < disparity.rows; ++v)
  {
    for (int u = 0; u < disparity.cols; ++u)
    {
      left_valid +=
          pair.occluded_left.at<uint8_t>(v, u) && isValidDisparity(disparity.at<float>(v, u));
    }
  }
  EXPECT_LT(left_valid, 0.1 * occluded);
  const DisparityErrors e = evaluateDisparity(disparity, pair.disparity_left, visibleMask(pair));
  EXPECT_LT(e.bad2, 0.08);
}

TEST(ElasMatcher, MiddleburyPresetFillsTheOcclusionWithTheBackground)
{
  SyntheticSceneConfig scene = wallAndBoxScene(testCamera(), 3.0, 0.0, 1.2);
  scene.noise_stddev = 1.0;
  const SyntheticStereoPair pair = renderSyntheticPair(scene);
  ElasMatcher matcher(ElasConfig::fromPreset(ElasPreset::kMiddlebury));
  const cv::Mat disparity = matcher.match(pair.left, pair.right);
  // Every pixel has a disparity
  EXPECT_EQ(evaluateDisparity(disparity, pair.disparity_left).density, 1.0);
  // and the half-occluded band takes the wall's (background) disparity
  const DisparityErrors band =
      evaluateDisparity(disparity, pair.disparity_left, pair.occluded_left);
  EXPECT_LT(band.bad2, 0.1);
  const DisparityErrors all = evaluateDisparity(disparity, pair.disparity_left);
  EXPECT_LT(all.bad2, 0.08);
}

TEST(ElasMatcher, BlandPanelGetsItsDepthAndTheOcclusionStaysInvalid)
{
  // Given a bland panel (10 % of the wall's contrast, like the wagon's side) at 1.2 m in front
  // of a textured wall at 3 m, whose wall band on its left is hidden from the right camera
  SyntheticSceneConfig scene = wallAndBoxScene(testCamera(), 3.0, 0.0, 1.2);
  scene.boxes[0].texture.contrast = 0.1;
  scene.noise_stddev = 1.0;
  const SyntheticStereoPair pair = renderSyntheticPair(scene);
  cv::Mat panel(pair.left.size(), CV_8UC1, cv::Scalar(0));
  const float panel_disparity = 168.0f * 0.27f / 1.2f;
  for (int v = 0; v < panel.rows; ++v)
  {
    for (int u = 0; u < panel.cols; ++u)
    {
      panel.at<uint8_t>(v, u) =
          std::abs(pair.disparity_left.at<float>(v, u) - panel_disparity) < 1.0f ? 255 : 0;
    }
  }
  // Its inside: the outline's pixels mix the panel and the wall.
  cv::erode(panel, panel, cv::Mat(), cv::Point(-1, -1), 2);
  ASSERT_GT(cv::countNonZero(panel), 2000);
  // When matched with the robotics preset
  ElasMatcher matcher(ElasConfig::fromPreset(ElasPreset::kRobotics));
  const cv::Mat disparity = matcher.match(pair.left, pair.right);
  // Then nearly all the panel has its own disparity
  const DisparityErrors on_panel = evaluateDisparity(disparity, pair.disparity_left, panel);
  EXPECT_GT(on_panel.density, 0.9);
  EXPECT_LT(on_panel.bad2_estimated, 0.02);
  // and the half-occluded wall band keeps no made-up disparity
  const DisparityErrors band =
      evaluateDisparity(disparity, pair.disparity_left, pair.occluded_left);
  EXPECT_LT(band.density, 0.2);
}

TEST(ElasMatcher, RoboticsPresetExtendsTheWallIntoTheLeftBand)
{
  // Given a textured wall at 2 m (disparity 22.7 px): its pixels left of u = 22.7 have their
  // partner left of the right image, nothing to check them against
  const SyntheticStereoPair pair = renderSyntheticPair(wallOnly(2.0, 0.0));
  cv::Mat band(pair.left.size(), CV_8UC1, cv::Scalar(0));
  band.colRange(0, 20).setTo(255);
  // When matched with the robotics preset
  ElasConfig config = ElasConfig::fromPreset(ElasPreset::kRobotics);
  const DisparityErrors extended = evaluateDisparity(
      ElasMatcher(config).match(pair.left, pair.right), pair.disparity_left, band);
  // Then the band continues the wall matched on its right
  EXPECT_GT(extended.density, 0.9);
  EXPECT_LT(extended.bad1_estimated, 0.02);
  // and without the extension it stays invalid
  config.band_extension_run_px = 0;
  const DisparityErrors unchecked = evaluateDisparity(
      ElasMatcher(config).match(pair.left, pair.right), pair.disparity_left, band);
  EXPECT_LT(unchecked.density, 0.1);
}

TEST(ElasMatcher, ThreadsGiveTheSameResult)
{
  const SyntheticStereoPair pair =
      renderSyntheticPair(wallAndBoxScene(testCamera(), 3.0, 0.3, 1.2));
  ElasConfig config = ElasConfig::fromPreset(ElasPreset::kRobotics);
  ElasMatcher one(config);
  config.threads = 3;
  ElasMatcher three(config);
  const cv::Mat a = one.match(pair.left, pair.right);
  const cv::Mat b = three.match(pair.left, pair.right);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(ElasMatcher, BlankImagesGiveAnEmptyResult)
{
  const cv::Mat blank(240, 320, CV_8UC1, cv::Scalar(90));
  for (ElasPreset preset : {ElasPreset::kRobotics, ElasPreset::kMiddlebury})
  {
    ElasMatcher matcher(ElasConfig::fromPreset(preset));
    cv::Mat disparity;
    ASSERT_NO_THROW(disparity = matcher.match(blank, blank));
    ASSERT_EQ(disparity.size(), blank.size());
    EXPECT_EQ(cv::countNonZero(disparity >= 0.0f), 0);
    EXPECT_TRUE(matcher.supportPoints().empty());
  }
}

TEST(ElasMatcher, DegenerateInputsAreRefusedWithAReason)
{
  ElasMatcher matcher;
  const cv::Mat image(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(expectThrowMessage([&] { matcher.match(cv::Mat(), image); }).find("empty"),
            std::string::npos);
  EXPECT_NE(expectThrowMessage([&] { matcher.match(image, cv::Mat(200, 320, CV_8UC1)); })
                .find("sizes differ"),
            std::string::npos);
  EXPECT_NE(
      expectThrowMessage([&] { matcher.match(image, cv::Mat(240, 320, CV_8UC3)); }).find("CV_8UC1"),
      std::string::npos);
  EXPECT_NE(
      expectThrowMessage([&] { matcher.match(cv::Mat(8, 8, CV_8UC1), cv::Mat(8, 8, CV_8UC1)); })
          .find("smaller than the minimum"),
      std::string::npos);
  // Default range 0..63 on a 40 px wide image
  const cv::Mat narrow(100, 40, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(expectThrowMessage([&] { matcher.match(narrow, narrow); }).find("disp_max_px"),
            std::string::npos);
}

TEST(ElasMatcher, SmallestAcceptedImageDoesNotCrash)
{
  ElasConfig config;
  config.disp_max_px = 4;
  ElasMatcher matcher(config);
  const int n = ElasMatcher::minImageSize();
  cv::Mat left(n, n, CV_8UC1);
  cv::randu(left, 0, 255);
  cv::Mat disparity;
  ASSERT_NO_THROW(disparity = matcher.match(left, left));
  EXPECT_EQ(disparity.size(), left.size());
}

TEST(ElasMatcher, InvalidConfigIsRefusedNamingTheField)
{
  ElasConfig config;
  config.beta = 0.0;
  EXPECT_NE(validate(config).find("beta"), std::string::npos);
  EXPECT_THROW(ElasMatcher{config}, std::invalid_argument);
  config = ElasConfig();
  config.disp_max_px = config.disp_min_px;
  EXPECT_NE(validate(config).find("disp_max_px"), std::string::npos);
  EXPECT_TRUE(validate(ElasConfig::fromPreset(ElasPreset::kMiddlebury)).empty());
  config = ElasConfig();
  config.fill_check_cost = -1;
  EXPECT_NE(validate(config).find("fill_check_cost"), std::string::npos);
  config = ElasConfig();
  config.band_extension_run_px = -1;
  EXPECT_NE(validate(config).find("band_extension_run_px"), std::string::npos);
  config = ElasConfig();
  config.threads = 0;
  EXPECT_NE(validate(config).find("threads"), std::string::npos);
}

TEST(ElasMatcher, PresetsAreFoundByName)
{
  ElasPreset preset;
  ASSERT_TRUE(presetFromName("middlebury", &preset));
  EXPECT_EQ(preset, ElasPreset::kMiddlebury);
  ASSERT_TRUE(presetFromName("robotics", &preset));
  EXPECT_EQ(preset, ElasPreset::kRobotics);
  EXPECT_FALSE(presetFromName("fast", &preset));
}

}  // namespace
}  // namespace vision
}  // namespace surface_teleop
