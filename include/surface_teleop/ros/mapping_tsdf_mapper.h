// ROS glue of the tsdf_mapper node: rosparams -> the map's and mesher's Configs, a
// stereo_msgs/DisparityImage + camera_info -> DepthImage, block meshes -> rviz markers.
// Plain functions, thread-safe (readTsdfMapperParams reads the parameter server, at start-up).
#pragma once

#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/tsdf_map.h"
#include "surface_teleop/ros/param_reader.h"

#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>
#include <stereo_msgs/DisparityImage.h>
#include <visualization_msgs/Marker.h>

#include <string>

namespace surface_teleop
{
namespace ros_glue
{
struct TsdfMapperParams
{
  mapping::TsdfMap::Config map;
  mapping::BlockMesher::Config mesher;
  double mesh_rate_hz = 1.0;      // /map/mesh updates
  std::string map_frame = "map";  // the TSDF's frame (REP-105)
  double tf_timeout_s = 0.2;      // wait for the camera's pose at the frame's stamp
  std::string save_directory;     // ~save_map's folder; empty: $ROS_HOME (or ~/.ros)
  double status_period_s = 10.0;  // the log line with the figures
};

// Reads every parameter of the private NodeHandle (names = the fields' names, the map's and
// mesher's flat: voxel_size_m, truncation_m, ..., min_weight); throws ParameterError naming the
// first bad one.
TsdfMapperParams readTsdfMapperParams(const ParamReader& params);

// Depth of a disparity image (32FC1, the stereo_depth node's) with the principal point of the
// left camera_info; false with a reason when the message is malformed or the two disagree.
bool depthFromDisparityMsg(const stereo_msgs::DisparityImage& disparity,
                           const sensor_msgs::CameraInfo& left_info, double min_depth_m,
                           double max_depth_m, mapping::DepthImage* depth, std::string* why);

// rviz marker id of a block: 10 bits of x and y and 11 of z (unique within +-512 blocks of the
// origin horizontally: +-205 m at 5 cm voxels), non-negative.
int markerId(const mapping::GridIndex& block_index);

// The block's TRIANGLE_LIST marker in `header`'s frame (ADD), or its DELETE when mesh is null.
// Coloured by the block's height (one colour per block: per-vertex colours would cost 16 bytes
// a vertex more).
void toMarker(const mapping::GridIndex& block_index, const mapping::BlockMesh* mesh,
              double block_side_m, const std_msgs::Header& header,
              visualization_msgs::Marker* marker);

}  // namespace ros_glue
}  // namespace surface_teleop
