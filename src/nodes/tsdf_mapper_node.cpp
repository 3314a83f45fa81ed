// tsdf_mapper: the on-board map (paper, Section III). Integrates stereo_depth's disparity into a
// voxel-hashed TSDF at the camera's pose from tf (map -> the disparity's frame, at its stamp),
// publishes the mesh of the blocks changed since the previous update on /map/mesh
// (MarkerArray, one TRIANGLE_LIST per block, DELETE for a block whose surface went away) at
// mesh_rate_hz, and writes the mesh (PLY) and the occupancy (OctoMap .bt) on ~save_map.
// Everything runs on the one spinner thread: the map is never shared.
#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/map_export.h"
#include "surface_teleop/mapping/tsdf_map.h"
#include "surface_teleop/ros/mapping_tsdf_mapper.h"
#include "surface_teleop/ros/param_reader.h"

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_srvs/Trigger.h>
#include <stereo_msgs/DisparityImage.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

namespace surface_teleop
{
class TsdfMapperNode
{
public:
  TsdfMapperNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : params_(ros_glue::readTsdfMapperParams(ros_glue::ParamReader(pnh))),
      map_(params_.map),
      mesher_(params_.mesher),
      tf_listener_(tf_buffer_)
  {
    mesh_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/map/mesh", 10);
    status_pub_ = pnh.advertise<diagnostic_msgs::DiagnosticStatus>("status", 1);
    info_sub_ = nh.subscribe("/stereo/left/camera_info", 1, &TsdfMapperNode::onInfo, this);
    disparity_sub_ = nh.subscribe("/stereo/disparity", 2, &TsdfMapperNode::onDisparity, this);
    save_srv_ = pnh.advertiseService("save_map", &TsdfMapperNode::onSaveMap, this);
    mesh_timer_ = nh.createTimer(ros::Duration(1.0 / params_.mesh_rate_hz),
                                 &TsdfMapperNode::onMeshTimer, this);
    status_timer_ = nh.createTimer(ros::Duration(params_.status_period_s),
                                   &TsdfMapperNode::onStatusTimer, this);
    ROS_INFO(
        "tsdf_mapper: %.3f m voxels, truncation %.3f m, depth [%.2f, %.2f] m, mesh at %.1f Hz "
        "in %s",
        params_.map.voxel_size_m, params_.map.truncation_m, params_.map.min_depth_m,
        params_.map.max_depth_m, params_.mesh_rate_hz, params_.map_frame.c_str());
  }

private:
  void onInfo(const sensor_msgs::CameraInfoConstPtr& info)
  {
    left_info_ = info;
  }

  void onDisparity(const stereo_msgs::DisparityImageConstPtr& msg)
  {
    if (!left_info_)
    {
      ROS_WARN_THROTTLE(5.0, "tsdf_mapper: no /stereo/left/camera_info yet, disparity dropped");
      ++dropped_;
      return;
    }
    mapping::DepthImage depth;
    std::string why;
    if (!ros_glue::depthFromDisparityMsg(*msg, *left_info_, params_.map.min_depth_m,
                                         params_.map.max_depth_m, &depth, &why))
    {
      ROS_ERROR_THROTTLE(5.0, "tsdf_mapper: disparity dropped: %s", why.c_str());
      ++dropped_;
      return;
    }
    const std::string& camera_frame = msg->header.frame_id;
    geometry_msgs::TransformStamped T_M_C_msg;
    try
    {
      T_M_C_msg = tf_buffer_.lookupTransform(params_.map_frame, camera_frame, msg->header.stamp,
                                             ros::Duration(params_.tf_timeout_s));
    }
    catch (const tf2::TransformException& e)
    {
      ROS_WARN_THROTTLE(5.0,
                        "tsdf_mapper: no pose of '%s' in '%s' at the disparity's stamp, frame "
                        "dropped: %s",
                        camera_frame.c_str(), params_.map_frame.c_str(), e.what());
      ++dropped_;
      return;
    }
    const Eigen::Isometry3d T_M_C = tf2::transformToEigen(T_M_C_msg);
    if (!T_M_C.matrix().allFinite())
    {
      ROS_ERROR_THROTTLE(5.0, "tsdf_mapper: the pose of '%s' is not finite, frame dropped",
                         camera_frame.c_str());
      ++dropped_;
      return;
    }
    const double start = threadCpuMs();
    const mapping::TsdfMap::IntegrationStats stats = map_.integrate(depth, T_M_C);
    integrate_ms_ += threadCpuMs() - start;
    ++integrated_;
    voxels_updated_ += stats.voxels_updated;
  }

  void onMeshTimer(const ros::TimerEvent&)
  {
    const double start = threadCpuMs();
    const std::vector<mapping::GridIndex> changed = mesher_.update(&map_);
    mesh_ms_ += threadCpuMs() - start;
    ++mesh_updates_;
    if (changed.empty())
      return;
    visualization_msgs::MarkerArray markers;
    markers.markers.resize(changed.size());
    std_msgs::Header header;
    header.frame_id = params_.map_frame;
    header.stamp = ros::Time::now();
    for (size_t i = 0; i < changed.size(); ++i)
      ros_glue::toMarker(changed[i], mesher_.mesh(changed[i]), map_.blockSideM(), header,
                         &markers.markers[i]);
    const uint32_t bytes = ros::serialization::serializationLength(markers);
    if (bytes_sent_ == 0)
      first_mesh_time_ = ros::Time::now();
    bytes_sent_ += bytes;
    last_mesh_bytes_ = bytes;
    last_mesh_blocks_ = changed.size();
    mesh_pub_.publish(markers);
  }

  void onStatusTimer(const ros::TimerEvent&)
  {
    const double elapsed_s = bytes_sent_ > 0 ? (ros::Time::now() - first_mesh_time_).toSec() : 0.0;
    const double bytes_per_s = elapsed_s > 0.0 ? bytes_sent_ / elapsed_s : 0.0;
    const double integrate_ms = integrated_ ? integrate_ms_ / integrated_ : 0.0;
    const double mesh_ms = mesh_updates_ ? mesh_ms_ / mesh_updates_ : 0.0;
    ROS_INFO(
        "tsdf_mapper: %zu frames integrated (%zu dropped), %.2f ms per frame; %zu blocks, "
        "%.1f MB; mesh %zu triangles, %.2f ms per update, last %zu blocks in %u bytes; "
        "/map/mesh %.1f kB/s over %.0f s",
        integrated_, dropped_, integrate_ms, map_.blockCount(), map_.memoryBytes() / 1e6,
        mesher_.triangleCount(), mesh_ms, last_mesh_blocks_, last_mesh_bytes_, bytes_per_s / 1e3,
        elapsed_s);
    diagnostic_msgs::DiagnosticStatus status;
    status.name = "tsdf_mapper";
    status.hardware_id = params_.map_frame;
    status.level = integrated_ > 0 ? diagnostic_msgs::DiagnosticStatus::OK
                                   : diagnostic_msgs::DiagnosticStatus::WARN;
    status.message = integrated_ > 0 ? "mapping" : "no depth frame integrated yet";
    auto add = [&status](const std::string& key, double value)
    {
      diagnostic_msgs::KeyValue kv;
      kv.key = key;
      kv.value = std::to_string(value);
      status.values.push_back(kv);
    };
    add("frames_integrated", static_cast<double>(integrated_));
    add("frames_dropped", static_cast<double>(dropped_));
    add("integrate_ms_mean", integrate_ms);
    add("mesh_update_ms_mean", mesh_ms);
    add("voxels_updated", static_cast<double>(voxels_updated_));
    add("blocks", static_cast<double>(map_.blockCount()));
    add("memory_bytes", static_cast<double>(map_.memoryBytes()));
    add("triangles", static_cast<double>(mesher_.triangleCount()));
    add("mesh_bytes_sent", static_cast<double>(bytes_sent_));
    add("mesh_bytes_per_s", bytes_per_s);
    status_pub_.publish(status);
  }

  bool onSaveMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    // The mesh of every block, changed ones included.
    mesher_.update(&map_);
    std::string dir = params_.save_directory;
    if (dir.empty())
    {
      const char* ros_home = std::getenv("ROS_HOME");
      const char* home = std::getenv("HOME");
      dir = ros_home ? ros_home : std::string(home ? home : ".") + "/.ros";
    }
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof(stamp), "%Y%m%d_%H%M%S", std::gmtime(&now));
    std::error_code error;
    std::filesystem::create_directories(dir, error);
    const std::string base = dir + "/tsdf_map_" + stamp;
    mapping::ExportStats stats;
    std::string why;
    if (!mapping::writePly(mesher_, base + ".ply", &stats, &why) ||
        !mapping::writeOctomap(map_, params_.mesher.min_weight, base + ".bt", &stats, &why))
    {
      res.success = false;
      res.message = why;
      ROS_ERROR("tsdf_mapper: save_map failed: %s", why.c_str());
      return true;
    }
    res.success = true;
    res.message = base + ".ply " + base + ".bt";
    ROS_INFO("tsdf_mapper: saved %s.ply (%zu triangles) and %s.bt (%zu occupied, %zu free voxels)",
             base.c_str(), stats.triangles, base.c_str(), stats.occupied_voxels, stats.free_voxels);
    return true;
  }

  static double threadCpuMs()
  {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
  }

  ros_glue::TsdfMapperParams params_;
  mapping::TsdfMap map_;
  mapping::BlockMesher mesher_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher mesh_pub_, status_pub_;
  ros::Subscriber info_sub_, disparity_sub_;
  ros::ServiceServer save_srv_;
  ros::Timer mesh_timer_, status_timer_;
  sensor_msgs::CameraInfoConstPtr left_info_;
  size_t integrated_ = 0, dropped_ = 0, voxels_updated_ = 0, mesh_updates_ = 0;
  size_t last_mesh_blocks_ = 0;
  uint32_t last_mesh_bytes_ = 0;
  double integrate_ms_ = 0.0, mesh_ms_ = 0.0;
  uint64_t bytes_sent_ = 0;
  ros::Time first_mesh_time_;
};
}  // namespace surface_teleop

int main(int argc, char** argv)
{
  ros::init(argc, argv, "tsdf_mapper");
  try
  {
    surface_teleop::TsdfMapperNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("tsdf_mapper: %s", e.what());
    return 1;
  }
  return 0;
}
