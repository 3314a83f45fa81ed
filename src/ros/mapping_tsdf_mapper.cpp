#include "surface_teleop/ros/mapping_tsdf_mapper.h"

#include <sensor_msgs/image_encodings.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace surface_teleop
{
namespace ros_glue
{
TsdfMapperParams readTsdfMapperParams(const ParamReader& params)
{
  TsdfMapperParams p;
  mapping::TsdfMap::Config& m = p.map;
  params.read("voxel_size_m", &m.voxel_size_m);
  params.read("truncation_m", &m.truncation_m);
  params.read("min_depth_m", &m.min_depth_m);
  params.read("max_depth_m", &m.max_depth_m);
  double max_weight = m.max_weight;
  params.read("max_weight", &max_weight);
  m.max_weight = static_cast<float>(max_weight);
  params.read("full_weight_depth_m", &m.full_weight_depth_m);
  params.read("max_depth_step_ratio", &m.max_depth_step_ratio);
  params.read("min_point_z_m", &m.min_point_z_m);
  params.read("depth_edge_radius_px", &m.depth_edge_radius_px);
  params.read("allocation_stride_px", &m.allocation_stride_px);
  std::string why = mapping::validate(m);
  if (!why.empty())
  {
    // validate() names the field, which is the parameter's name.
    throw ParameterError("invalid parameter in " + params.resolved("") + ": " + why);
  }
  double min_weight = p.mesher.min_weight;
  params.read("min_weight", &min_weight);
  p.mesher.min_weight = static_cast<float>(min_weight);
  why = mapping::validate(p.mesher);
  if (!why.empty())
    throw ParameterError("invalid parameter in " + params.resolved("") + ": " + why);

  params.read("mesh_rate_hz", &p.mesh_rate_hz);
  params.read("map_frame", &p.map_frame);
  params.read("tf_timeout_s", &p.tf_timeout_s);
  params.read("save_directory", &p.save_directory);
  params.read("status_period_s", &p.status_period_s);
  if (!(p.mesh_rate_hz > 0.0 && p.mesh_rate_hz <= 20.0))
    throw ParameterError("parameter " + params.resolved("mesh_rate_hz") + " must be in (0, 20] Hz");
  if (p.map_frame.empty())
    throw ParameterError("parameter " + params.resolved("map_frame") + " must not be empty");
  if (!(p.tf_timeout_s >= 0.0 && p.tf_timeout_s <= 5.0))
    throw ParameterError("parameter " + params.resolved("tf_timeout_s") + " must be in [0, 5] s");
  if (!(p.status_period_s > 0.0))
    throw ParameterError("parameter " + params.resolved("status_period_s") + " must be > 0 s");
  return p;
}

bool depthFromDisparityMsg(const stereo_msgs::DisparityImage& disparity,
                           const sensor_msgs::CameraInfo& left_info, double min_depth_m,
                           double max_depth_m, mapping::DepthImage* depth, std::string* why)
{
  const sensor_msgs::Image& image = disparity.image;
  std::ostringstream reason;
  if (image.encoding != sensor_msgs::image_encodings::TYPE_32FC1)
    reason << "disparity encoding is '" << image.encoding << "', expected 32FC1";
  else if (image.is_bigendian)
    reason << "big-endian disparity images are not supported";
  else if (image.width == 0 || image.height == 0 || image.step < image.width * sizeof(float) ||
           image.step % sizeof(float) != 0 ||
           image.data.size() < static_cast<size_t>(image.step) * image.height)
    reason << "disparity image data does not match its " << image.width << "x" << image.height
           << " size and step " << image.step;
  else if (!(std::isfinite(disparity.f) && disparity.f > 0.0f && std::isfinite(disparity.T) &&
             disparity.T > 0.0f))
    reason << "disparity f (" << disparity.f << ") and T (" << disparity.T << ") must be > 0";
  else if (left_info.width != image.width || left_info.height != image.height)
    reason << "left camera_info is " << left_info.width << "x" << left_info.height
           << " but the disparity is " << image.width << "x" << image.height;
  else if (!(left_info.P[5] > 0.0) || std::abs(left_info.P[0] - disparity.f) > 1e-3 * disparity.f)
    reason << "left camera_info's fx (" << left_info.P[0] << ") differs from the disparity's f ("
           << disparity.f << ")";
  if (!reason.str().empty())
  {
    *why = reason.str();
    return false;
  }
  *depth = mapping::depthFromDisparity(
      reinterpret_cast<const float*>(image.data.data()), static_cast<int>(image.width),
      static_cast<int>(image.height), static_cast<int>(image.step / sizeof(float)), disparity.f,
      left_info.P[5], left_info.P[2], left_info.P[6], disparity.T, min_depth_m, max_depth_m);
  return true;
}

int markerId(const mapping::GridIndex& b)
{
  return (b.x() & 0x3ff) | (b.y() & 0x3ff) << 10 | (b.z() & 0x7ff) << 20;
}

void toMarker(const mapping::GridIndex& block_index, const mapping::BlockMesh* mesh,
              double block_side_m, const std_msgs::Header& header,
              visualization_msgs::Marker* marker)
{
  marker->header = header;
  marker->ns = "tsdf_mesh";
  marker->id = markerId(block_index);
  marker->type = visualization_msgs::Marker::TRIANGLE_LIST;
  marker->points.clear();
  if (!mesh)
  {
    marker->action = visualization_msgs::Marker::DELETE;
    return;
  }
  marker->action = visualization_msgs::Marker::ADD;
  marker->pose.orientation.w = 1.0;
  marker->scale.x = marker->scale.y = marker->scale.z = 1.0;
  // Height from 0 to 8 m: blue (floor) through green to red (the pillar's top).
  const double h = std::clamp((block_index.z() + 0.5) * block_side_m / 8.0, 0.0, 1.0);
  marker->color.r = static_cast<float>(std::clamp(2.0 * h - 1.0, 0.0, 1.0));
  marker->color.g = static_cast<float>(1.0 - std::abs(2.0 * h - 1.0));
  marker->color.b = static_cast<float>(std::clamp(1.0 - 2.0 * h, 0.0, 1.0));
  marker->color.a = 1.0f;
  marker->points.resize(mesh->triangles_m.size());
  for (size_t i = 0; i < mesh->triangles_m.size(); ++i)
  {
    marker->points[i].x = mesh->triangles_m[i].x();
    marker->points[i].y = mesh->triangles_m[i].y();
    marker->points[i].z = mesh->triangles_m[i].z();
  }
}

}  // namespace ros_glue
}  // namespace surface_teleop
