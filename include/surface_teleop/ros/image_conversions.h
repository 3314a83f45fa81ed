// cv::Mat -> sensor_msgs/Image for the two image types the project publishes (mono8 camera
// images, 32FC1 depth), shared by the simulated camera and the image nodes' tests.
#pragma once

#include <ros/time.h>
#include <sensor_msgs/Image.h>

#include <opencv2/core.hpp>

#include <string>

namespace surface_teleop
{
namespace ros_glue
{
// CV_8UC1 becomes mono8, CV_32FC1 32FC1 (rows packed, little-endian); any other type throws
// std::invalid_argument.
sensor_msgs::ImagePtr toImageMessage(const cv::Mat& mat, const ros::Time& stamp,
                                     const std::string& frame_id);

}  // namespace ros_glue
}  // namespace surface_teleop
