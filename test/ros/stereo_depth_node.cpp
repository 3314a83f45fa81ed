// Checker of stereo_depth_node.test: publishes a synthetic rectified pair (a box 1.5 m in
// front of a wall at 3 m, the on-board camera's geometry) with its camera_infos, and checks
// what stereo_depth publishes.
#include "surface_teleop/ros/image_conversions.h"
#include "surface_teleop/ros/param_reader.h"
#include "surface_teleop/ros/vision_stereo_depth.h"
#include "surface_teleop/vision/synthetic_stereo.h"

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <stereo_msgs/DisparityImage.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <mutex>
#include <set>
#include <vector>

namespace surface_teleop
{
namespace
{
constexpr double kWallDepthM = 3.0;
constexpr double kBoxDepthM = 1.5;

class StereoDepthNodeTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    camera_ = vision::StereoCameraConfig();  // 640x480, 100 deg, 27 cm
    vision::SyntheticSceneConfig scene =
        vision::wallAndBoxScene(camera_, kWallDepthM, 0.0, kBoxDepthM);
    scene.noise_stddev = 1.0;
    pair_ = vision::renderSyntheticPair(scene);
    left_pub_ = nh_.advertise<sensor_msgs::Image>("/stereo/left/image_raw", 2);
    right_pub_ = nh_.advertise<sensor_msgs::Image>("/stereo/right/image_raw", 2);
    left_info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("/stereo/left/camera_info", 2);
    right_info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("/stereo/right/camera_info", 2);
    points_sub_ = nh_.subscribe("/stereo/points", 5, &StereoDepthNodeTest::onPoints, this);
    disparity_sub_ = nh_.subscribe("/stereo/disparity", 5, &StereoDepthNodeTest::onDisparity, this);
  }

  sensor_msgs::CameraInfo toInfo(bool right, const ros::Time& stamp) const
  {
    sensor_msgs::CameraInfo info;
    info.header.stamp = stamp;
    info.header.frame_id = right ? "stereo_right_optical" : "stereo_left_optical";
    info.width = camera_.width_px;
    info.height = camera_.height_px;
    info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    info.K = {camera_.fx_px, 0, camera_.cx_px, 0, camera_.fy_px, camera_.cy_px, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {camera_.fx_px,
              0,
              camera_.cx_px,
              right ? -camera_.fx_px * camera_.baseline_m : 0.0,
              0,
              camera_.fy_px,
              camera_.cy_px,
              0,
              0,
              0,
              1,
              0};
    return info;
  }

  void publishPair(const cv::Mat& left, const cv::Mat& right, const ros::Time& stamp,
                   const std::string& encoding = "mono8")
  {
    sensor_msgs::Image l = *ros_glue::toImageMessage(left, stamp, "stereo_left_optical");
    sensor_msgs::Image r = *ros_glue::toImageMessage(right, stamp, "stereo_right_optical");
    r.encoding = encoding;
    left_info_pub_.publish(toInfo(false, stamp));
    right_info_pub_.publish(toInfo(true, stamp));
    left_pub_.publish(l);
    right_pub_.publish(r);
  }

  void waitForSubscribers()
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < deadline &&
           (left_pub_.getNumSubscribers() == 0 || right_pub_.getNumSubscribers() == 0 ||
            left_info_pub_.getNumSubscribers() == 0 || right_info_pub_.getNumSubscribers() == 0 ||
            points_sub_.getNumPublishers() == 0))
    {
      ros::WallDuration(0.05).sleep();
    }
  }

  // Publishes good pairs at 10 Hz until a cloud arrives; the cloud's stamp, or zero.
  ros::Time publishUntilCloud(double timeout_s)
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
    std::set<ros::Time> sent;
    while (ros::ok() && ros::WallTime::now() < deadline)
    {
      const ros::Time stamp = ros::Time::now();
      sent.insert(stamp);
      publishPair(pair_.left, pair_.right, stamp);
      ros::WallDuration(0.1).sleep();
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& cloud : clouds_)
      {
        if (sent.count(cloud.header.stamp))
        {
          return cloud.header.stamp;
        }
      }
    }
    return ros::Time();
  }

  void onPoints(const sensor_msgs::PointCloud2& cloud)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    clouds_.push_back(cloud);
  }
  void onDisparity(const stereo_msgs::DisparityImage& disparity)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    disparities_.push_back(disparity);
  }

  ros::NodeHandle nh_;
  vision::StereoCameraConfig camera_;
  vision::SyntheticStereoPair pair_;
  ros::Publisher left_pub_, right_pub_, left_info_pub_, right_info_pub_;
  ros::Subscriber points_sub_, disparity_sub_;
  std::mutex mutex_;
  std::vector<sensor_msgs::PointCloud2> clouds_;
  std::vector<stereo_msgs::DisparityImage> disparities_;
};

TEST_F(StereoDepthNodeTest, PublishesACloudWithPlausibleDepths)
{
  waitForSubscribers();
  const ros::Time stamp = publishUntilCloud(30.0);
  ASSERT_FALSE(stamp.isZero()) << "no /stereo/points for the published pair";

  std::lock_guard<std::mutex> lock(mutex_);
  const auto cloud =
      std::find_if(clouds_.begin(), clouds_.end(),
                   [&](const sensor_msgs::PointCloud2& c) { return c.header.stamp == stamp; });
  EXPECT_EQ(cloud->header.frame_id, "stereo_left_optical");
  // Most of the image is textured and seen by both cameras.
  EXPECT_GT(cloud->width * cloud->height, 0.6 * camera_.width_px * camera_.height_px);
  // Every point lies between the box's front face and the wall (the wall is fronto-parallel, so
  // its depth is 3 m everywhere): allow 5 % for matching errors.
  size_t plausible = 0;
  size_t total = 0;
  for (sensor_msgs::PointCloud2ConstIterator<float> z(*cloud, "z"); z != z.end(); ++z, ++total)
  {
    plausible += *z > 0.95 * kBoxDepthM && *z < 1.05 * kWallDepthM;
  }
  EXPECT_GT(static_cast<double>(plausible) / total, 0.97);

  const auto disparity =
      std::find_if(disparities_.begin(), disparities_.end(),
                   [&](const stereo_msgs::DisparityImage& d) { return d.header.stamp == stamp; });
  ASSERT_NE(disparity, disparities_.end());
  EXPECT_EQ(disparity->image.width, static_cast<unsigned>(camera_.width_px));
  EXPECT_EQ(disparity->image.encoding, "32FC1");
  EXPECT_NEAR(disparity->f * disparity->T, camera_.fx_px * camera_.baseline_m, 1e-3);
}

TEST_F(StereoDepthNodeTest, MismatchedImagesGiveNoOutputAndDoNotStopTheNode)
{
  waitForSubscribers();
  ASSERT_FALSE(publishUntilCloud(30.0).isZero());
  // A right image smaller than its camera_info says, then one in the wrong encoding.
  cv::Mat small;
  cv::resize(pair_.right, small, cv::Size(camera_.width_px / 2, camera_.height_px / 2));
  std::set<ros::Time> bad;
  for (int i = 0; i < 20; ++i)
  {
    const ros::Time stamp = ros::Time::now();
    bad.insert(stamp);
    if (i % 2 == 0)
    {
      publishPair(pair_.left, small, stamp);
    }
    else
    {
      publishPair(pair_.left, pair_.right, stamp, "bgr8");
    }
    ros::WallDuration(0.1).sleep();
  }
  ros::WallDuration(1.0).sleep();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& cloud : clouds_)
    {
      EXPECT_EQ(bad.count(cloud.header.stamp), 0u) << "a cloud was published for a bad pair";
    }
    for (const auto& disparity : disparities_)
    {
      EXPECT_EQ(bad.count(disparity.header.stamp), 0u);
    }
  }
  // The node is still there and still matching.
  EXPECT_FALSE(publishUntilCloud(30.0).isZero());
}

TEST(StereoDepthParams, ABadParameterIsRefusedByName)
{
  ros::NodeHandle ns("~bad_params");
  ns.setParam("beta", -1.0);
  try
  {
    ros_glue::readStereoDepthParams(ros_glue::ParamReader(ns));
    ADD_FAILURE() << "a negative beta was accepted";
  }
  catch (const ros_glue::ParameterError& e)
  {
    EXPECT_NE(std::string(e.what()).find("beta"), std::string::npos) << e.what();
  }
  ns.deleteParam("beta");
  ns.setParam("preset", "fastest");
  EXPECT_THROW(ros_glue::readStereoDepthParams(ros_glue::ParamReader(ns)),
               ros_glue::ParameterError);
  ns.setParam("preset", "middlebury");
  ns.setParam("rate_hz", 0.0);
  EXPECT_THROW(ros_glue::readStereoDepthParams(ros_glue::ParamReader(ns)),
               ros_glue::ParameterError);
  ns.deleteParam("rate_hz");
  EXPECT_NO_THROW(ros_glue::readStereoDepthParams(ros_glue::ParamReader(ns)));
}

}  // namespace
}  // namespace surface_teleop

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "stereo_depth_checker");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
