#include "surface_teleop/ros/image_conversions.h"

#include <sensor_msgs/image_encodings.h>

#include <boost/make_shared.hpp>

#include <cstring>
#include <stdexcept>

namespace surface_teleop
{
namespace ros_glue
{
sensor_msgs::ImagePtr toImageMessage(const cv::Mat& mat, const ros::Time& stamp,
                                     const std::string& frame_id)
{
  auto image = boost::make_shared<sensor_msgs::Image>();
  if (mat.type() == CV_8UC1)
    image->encoding = sensor_msgs::image_encodings::MONO8;
  else if (mat.type() == CV_32FC1)
    image->encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  else
    throw std::invalid_argument("toImageMessage: only CV_8UC1 and CV_32FC1 images");
  image->header.stamp = stamp;
  image->header.frame_id = frame_id;
  image->height = static_cast<std::uint32_t>(mat.rows);
  image->width = static_cast<std::uint32_t>(mat.cols);
  image->is_bigendian = 0;
  image->step = static_cast<std::uint32_t>(mat.cols * mat.elemSize());
  image->data.resize(static_cast<size_t>(image->step) * mat.rows);
  for (int r = 0; r < mat.rows; ++r)
    std::memcpy(&image->data[static_cast<size_t>(r) * image->step], mat.ptr(r), image->step);
  return image;
}

}  // namespace ros_glue
}  // namespace surface_teleop
