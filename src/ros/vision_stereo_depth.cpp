#include "surface_teleop/ros/vision_stereo_depth.h"

#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
// The on-board camera's fx b is 72.5 px m: 95 px reaches down to 0.76 m, closer than the
// inspection distances of the paper's missions.
constexpr int kDefaultDispMaxPx = 95;
}  // namespace

StereoDepthParams readStereoDepthParams(const ParamReader& params)
{
  StereoDepthParams p;
  params.read("preset", &p.preset);
  vision::ElasPreset preset;
  if (!vision::presetFromName(p.preset, &preset))
  {
    throw ParameterError("parameter " + params.resolved("preset") + " ('" + p.preset +
                         "') must be 'robotics' or 'middlebury'");
  }
  p.matcher = vision::ElasConfig::fromPreset(preset);
  p.matcher.disp_max_px = kDefaultDispMaxPx;
  params.read("rate_hz", &p.rate_hz);
  params.read("min_depth_m", &p.min_depth_m);
  params.read("max_depth_m", &p.max_depth_m);
  params.read("points_frame_id", &p.points_frame_id);
  if (!(p.rate_hz > 0.0 && p.rate_hz <= 100.0))
  {
    throw ParameterError("parameter " + params.resolved("rate_hz") + " must be in (0, 100] Hz");
  }
  if (!(p.min_depth_m >= 0.0 && p.max_depth_m > p.min_depth_m))
  {
    throw ParameterError("parameters " + params.resolved("min_depth_m") + " and " +
                         params.resolved("max_depth_m") + " must satisfy 0 <= min < max");
  }
  if (p.points_frame_id.empty())
  {
    throw ParameterError("parameter " + params.resolved("points_frame_id") + " must not be empty");
  }

  vision::ElasConfig& m = p.matcher;
  params.read("disp_min_px", &m.disp_min_px);
  params.read("disp_max_px", &m.disp_max_px);
  params.read("candidate_step_px", &m.candidate_step_px);
  params.read("support_ratio", &m.support_ratio);
  params.read("support_texture", &m.support_texture);
  params.read("lr_threshold_px", &m.lr_threshold_px);
  params.read("incon_window_cells", &m.incon_window_cells);
  params.read("incon_threshold_px", &m.incon_threshold_px);
  params.read("incon_min_support", &m.incon_min_support);
  params.read("redun_max_dist_cells", &m.redun_max_dist_cells);
  params.read("redun_threshold_px", &m.redun_threshold_px);
  params.read("add_border_support", &m.add_border_support);
  params.read("grid_size_px", &m.grid_size_px);
  params.read("grid_disp_radius_px", &m.grid_disp_radius_px);
  params.read("beta", &m.beta);
  params.read("gamma", &m.gamma);
  params.read("sigma_px", &m.sigma_px);
  params.read("sradius_px", &m.sradius_px);
  params.read("match_texture", &m.match_texture);
  params.read("subpixel", &m.subpixel);
  params.read("speckle_sim_threshold_px", &m.speckle_sim_threshold_px);
  params.read("speckle_size_px", &m.speckle_size_px);
  params.read("ipol_gap_width_px", &m.ipol_gap_width_px);
  params.read("discon_threshold_px", &m.discon_threshold_px);
  params.read("filter_median", &m.filter_median);
  params.read("filter_adaptive_mean", &m.filter_adaptive_mean);
  params.read("adaptive_mean_intensity_threshold", &m.adaptive_mean_intensity_threshold);
  params.read("ipol_fill_occlusions", &m.ipol_fill_occlusions);
  params.read("ipol_fill_border", &m.ipol_fill_border);
  params.read("fill_check_cost", &m.fill_check_cost);
  params.read("band_extension_run_px", &m.band_extension_run_px);
  params.read("threads", &m.threads);
  const std::string why = vision::validate(m);
  if (!why.empty())
  {
    // validate() names the field, which is the parameter's name.
    throw ParameterError("invalid matcher parameter in " + params.resolved("") + ": " + why);
  }
  return p;
}

bool stereoCameraFromInfo(const sensor_msgs::CameraInfo& left, const sensor_msgs::CameraInfo& right,
                          vision::StereoCameraConfig* camera, std::string* why)
{
  std::ostringstream reason;
  if (left.width != right.width || left.height != right.height)
  {
    reason << "left and right camera_info sizes differ (" << left.width << "x" << left.height
           << " vs " << right.width << "x" << right.height << ")";
  }
  else if (left.P[0] <= 0.0 || right.P[0] <= 0.0 || std::abs(left.P[0] - right.P[0]) > 1e-6 ||
           std::abs(left.P[2] - right.P[2]) > 1e-6 || std::abs(left.P[6] - right.P[6]) > 1e-6)
  {
    reason << "camera_info projections are not those of a rectified pair (fx, cx, cy differ or "
              "fx <= 0)";
  }
  else if (-right.P[3] / right.P[0] <= 0.0)
  {
    reason << "right camera_info P[3] (" << right.P[3]
           << ") must be -fx * baseline with a positive baseline";
  }
  if (!reason.str().empty())
  {
    *why = reason.str();
    return false;
  }
  camera->width_px = static_cast<int>(left.width);
  camera->height_px = static_cast<int>(left.height);
  camera->fx_px = left.P[0];
  camera->cx_px = left.P[2];
  camera->fy_px = left.P[5];
  camera->cy_px = left.P[6];
  camera->baseline_m = -right.P[3] / right.P[0];
  *why = vision::validate(*camera);
  return why->empty();
}

std::string checkImage(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info,
                       const std::string& side)
{
  std::ostringstream why;
  if (image.encoding != sensor_msgs::image_encodings::MONO8)
  {
    why << side << " image encoding is '" << image.encoding << "', expected mono8";
  }
  else if (image.width != info.width || image.height != info.height)
  {
    why << side << " image is " << image.width << "x" << image.height
        << " but its camera_info says " << info.width << "x" << info.height;
  }
  else if (image.step < image.width ||
           image.data.size() < static_cast<size_t>(image.step) * image.height)
  {
    why << side << " image data is shorter than step x height";
  }
  return why.str();
}

void toDisparityMsg(const cv::Mat& disparity, const vision::StereoCamera& camera,
                    const vision::ElasConfig& config, const std_msgs::Header& header,
                    stereo_msgs::DisparityImage* msg)
{
  msg->header = header;
  msg->image.header = header;
  msg->image.height = disparity.rows;
  msg->image.width = disparity.cols;
  msg->image.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  msg->image.is_bigendian = false;
  msg->image.step = disparity.cols * sizeof(float);
  msg->image.data.resize(static_cast<size_t>(msg->image.step) * disparity.rows);
  for (int v = 0; v < disparity.rows; ++v)
  {
    std::memcpy(&msg->image.data[static_cast<size_t>(v) * msg->image.step], disparity.ptr<float>(v),
                msg->image.step);
  }
  msg->f = static_cast<float>(camera.config().fx_px);
  msg->T = static_cast<float>(camera.config().baseline_m);
  msg->valid_window.x_offset = 0;
  msg->valid_window.y_offset = 0;
  msg->valid_window.width = disparity.cols;
  msg->valid_window.height = disparity.rows;
  msg->min_disparity = static_cast<float>(config.disp_min_px);
  msg->max_disparity = static_cast<float>(config.disp_max_px);
  // Sub-pixel disparities are continuous; 1/16 px is the customary quantum of this message.
  msg->delta_d = config.subpixel ? 1.0f / 16.0f : 1.0f;
}

void toPointCloud(const cv::Mat& disparity, const cv::Mat& left_image,
                  const vision::StereoCamera& camera, double min_depth_m, double max_depth_m,
                  const std_msgs::Header& header, sensor_msgs::PointCloud2* msg)
{
  std::vector<int> pixels;
  const std::vector<Eigen::Vector3f> points =
      camera.reprojectImage(disparity, min_depth_m, max_depth_m, &pixels);
  msg->header = header;
  msg->height = 1;
  msg->is_dense = true;
  sensor_msgs::PointCloud2Modifier modifier(*msg);
  modifier.setPointCloud2Fields(
      4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32);
  modifier.resize(points.size());
  sensor_msgs::PointCloud2Iterator<float> x(*msg, "x");
  sensor_msgs::PointCloud2Iterator<float> y(*msg, "y");
  sensor_msgs::PointCloud2Iterator<float> z(*msg, "z");
  sensor_msgs::PointCloud2Iterator<float> intensity(*msg, "intensity");
  for (size_t i = 0; i < points.size(); ++i, ++x, ++y, ++z, ++intensity)
  {
    *x = points[i].x();
    *y = points[i].y();
    *z = points[i].z();
    const int pixel = pixels[i];
    *intensity = left_image.at<uint8_t>(pixel / disparity.cols, pixel % disparity.cols);
  }
}

}  // namespace ros_glue
}  // namespace surface_teleop
