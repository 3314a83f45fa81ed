// cylinder_detector: before take-off (paper Section III), finds the faced pillar (or, in plane
// mode, the facade ahead) in a few of stereo_depth's clouds accumulated in the map frame, and
// proposes it on ~candidate with its fit quality and markers. Nothing changes the controller's
// surface until the operator accepts: ~accept sends the virtual surface (the structure plus the
// stand-off) to the controller's set_surface, ~reject drops the candidate and detects again.
// After Accept, in flight, every cloud is aligned on the accepted structure and the position
// that gives base_link is published as a fix for the state estimator (structure_tracker.h).
// doc/cylinder_detector.md.
#include "surface_teleop/AcceptCandidate.h"
#include "surface_teleop/ControllerStatus.h"
#include "surface_teleop/SurfaceCandidate.h"
#include "surface_teleop/detection/structure_detector.h"
#include "surface_teleop/ros/controller_conversions.h"
#include "surface_teleop/ros/detection_cylinder_detector.h"
#include "surface_teleop/ros/param_reader.h"
#include "surface_teleop/ros/teleop_command_link.h"

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

namespace surface_teleop
{
class CylinderDetectorNode
{
public:
  CylinderDetectorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : params_(ros_glue::readCylinderDetectorParams(ros_glue::ParamReader(pnh))),
      detector_(params_.detector),
      tf_listener_(tf_buffer_)
  {
    candidate_pub_ = pnh.advertise<SurfaceCandidate>("candidate", 1, true);
    markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    points_sub_ = nh.subscribe(params_.points_topic, 2, &CylinderDetectorNode::onPoints, this);
    status_sub_ =
        nh.subscribe(params_.controller_status_topic, 1, &CylinderDetectorNode::onStatus, this);
    accept_srv_ = pnh.advertiseService("accept", &CylinderDetectorNode::onAccept, this);
    reject_srv_ = pnh.advertiseService("reject", &CylinderDetectorNode::onReject, this);
    if (params_.track_accepted_structure)
      fix_pub_ =
          nh.advertise<geometry_msgs::PoseWithCovarianceStamped>(params_.position_fix_topic, 10);
    controller_ = std::make_unique<ros_glue::MissionActionClient>(pnh, params_.controller_node);
    candidate_.header.frame_id = params_.map_frame;
    publish("waiting for " + std::to_string(params_.frames_to_accumulate) + " clouds on " +
            points_sub_.getTopic());
    ROS_INFO("cylinder_detector: %s mode, %d clouds of %s per detection; Accept sends to %s",
             params_.mode.c_str(), params_.frames_to_accumulate, points_sub_.getTopic().c_str(),
             params_.controller_node.c_str());
  }

private:
  void onStatus(const ControllerStatus::ConstPtr& msg)
  {
    const bool on_ground = msg->state == ControllerStatus::STATE_IDLE;
    // In flight, detection waits for the surface (the operator validates the candidate there;
    // during the climb and the approach the detector would only take the VO's processor).
    const bool on_surface = !on_ground && msg->on_surface;
    on_plane_ = on_surface && msg->surface_type == ControllerStatus::SURFACE_PLANE;
    reference_M_ = Eigen::Vector3d(msg->xi_des.x, msg->xi_des.y, msg->xi_des.z);
    if (on_surface != on_surface_ && !on_surface && !accepted_)
      clearAccumulation();
    on_surface_ = on_surface;
    if (on_ground == on_ground_)
      return;
    on_ground_ = on_ground;
    if (!on_ground_ && !params_.detect_in_flight && !accepted_)
    {
      clearAccumulation();
      publish("stopped: the MAV has taken off (detection runs before take-off)");
    }
  }

  void onPoints(const sensor_msgs::PointCloud2::ConstPtr& msg)
  {
    if (accepted_ && tracker_)
    {
      track(*msg);
      return;
    }
    if (accepted_ || (!on_ground_ && !(params_.detect_in_flight && on_surface_)))
      return;
    geometry_msgs::TransformStamped T_M_C_msg;
    try
    {
      T_M_C_msg =
          tf_buffer_.lookupTransform(params_.map_frame, msg->header.frame_id, msg->header.stamp,
                                     ros::Duration(params_.tf_timeout_s));
    }
    catch (const tf2::TransformException& e)
    {
      ROS_WARN_THROTTLE(5.0, "cylinder_detector: cloud dropped, no transform %s -> %s: %s",
                        msg->header.frame_id.c_str(), params_.map_frame.c_str(), e.what());
      return;
    }
    if (!hasXyz(*msg))
    {
      ROS_ERROR_THROTTLE(5.0, "cylinder_detector: cloud on %s without float32 x, y, z: dropped",
                         points_sub_.getTopic().c_str());
      return;
    }
    const Eigen::Isometry3d T_M_C = tf2::transformToEigen(T_M_C_msg);
    sensor_msgs::PointCloud2ConstIterator<float> x(*msg, "x"), y(*msg, "y"), z(*msg, "z");
    for (; x != x.end(); ++x, ++y, ++z)
    {
      if (!std::isfinite(*x) || !std::isfinite(*y) || !std::isfinite(*z))
        continue;
      const Eigen::Vector3d p_M = T_M_C * Eigen::Vector3d(*x, *y, *z);
      cloud_M_.push_back(pcl::PointXYZ(static_cast<float>(p_M.x()), static_cast<float>(p_M.y()),
                                       static_cast<float>(p_M.z())));
    }
    // The optical frame looks along its z axis.
    sensor_M_ = T_M_C.translation();
    forward_M_ = T_M_C.linear().col(2);
    last_stamp_ = msg->header.stamp;
    if (++frames_ < params_.frames_to_accumulate)
      return;

    const detection::DetectionResult result =
        params_.mode == "plane" ? detector_.detectFacade(cloud_M_, sensor_M_, forward_M_)
                                : detector_.detectPillar(cloud_M_, sensor_M_, forward_M_);
    // The cloud a facade was found in: on Accept, the tracker places the facade in it
    // (reference_facade_on_detection).
    candidate_cloud_M_.clear();
    if (result.facade && params_.reference_facade_on_detection)
    {
      candidate_cloud_M_.swap(cloud_M_);  // kept as it is; read once, on Accept
      candidate_sensor_M_ = sensor_M_;
    }
    clearAccumulation();
    const std::uint32_t id = candidate_.id + 1;
    candidate_ = ros_glue::toCandidateMsg(result, params_);
    candidate_.id = id;
    candidate_.header.stamp = last_stamp_;
    publish(candidate_.status);
    ROS_INFO_THROTTLE(10.0, "cylinder_detector: candidate %u: %s", id, candidate_.status.c_str());
  }

  // The accepted structure in this cloud: the fix of base_link's position at its stamp.
  void track(const sensor_msgs::PointCloud2& msg)
  {
    if (!hasXyz(msg))
      return;
    geometry_msgs::TransformStamped T_M_C_msg, T_M_B_msg;
    try
    {
      T_M_C_msg = tf_buffer_.lookupTransform(params_.map_frame, msg.header.frame_id,
                                             msg.header.stamp, ros::Duration(params_.tf_timeout_s));
      T_M_B_msg = tf_buffer_.lookupTransform(params_.map_frame, params_.base_frame,
                                             msg.header.stamp, ros::Duration(params_.tf_timeout_s));
    }
    catch (const tf2::TransformException& e)
    {
      ROS_WARN_THROTTLE(5.0, "cylinder_detector: no fix from this cloud, no transform: %s",
                        e.what());
      return;
    }
    const Eigen::Isometry3d T_M_C = tf2::transformToEigen(T_M_C_msg);
    std::vector<Eigen::Vector3d> points_M;
    points_M.reserve(msg.width * msg.height);
    sensor_msgs::PointCloud2ConstIterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
    for (; x != x.end(); ++x, ++y, ++z)
    {
      if (std::isfinite(*x) && std::isfinite(*y) && std::isfinite(*z))
        points_M.push_back(T_M_C * Eigen::Vector3d(*x, *y, *z));
    }
    const detection::StructureAlignment a = tracker_->align(points_M, T_M_C.translation());
    ++clouds_tracked_;
    if (!a.valid)
    {
      ROS_INFO_THROTTLE(10.0, "cylinder_detector: no fix from this cloud: %s (%u of %u fused)",
                        a.reason.c_str(), fixes_published_, clouds_tracked_);
      return;
    }
    geometry_msgs::PoseWithCovarianceStamped fix;
    fix.header.stamp = msg.header.stamp;
    fix.header.frame_id = params_.map_frame;
    const Eigen::Isometry3d T_M_B = tf2::transformToEigen(T_M_B_msg);
    Eigen::Vector3d correction_m = a.correction_m;
    if (reference_ && std::isfinite(a.front_layer_m))
    {
      // The view's own front layer put on the front (from the reference it was aligned on),
      // then the view taken into the reference.
      correction_m +=
          reference_->ownFrontCorrection_m(-a.front_layer_m, params_.own_front_limit_m) *
          ros_glue::eigenNormal(tracked_);
      refineFacadeReference(-a.front_layer_m, T_M_C.translation());
    }
    const Eigen::Vector3d position = T_M_B.translation() + correction_m;
    fix.pose.pose.position.x = position.x();
    fix.pose.pose.position.y = position.y();
    fix.pose.pose.position.z = position.z();
    fix.pose.pose.orientation = T_M_B_msg.transform.rotation;
    // The orientation is not measured: its variance says so (REP 103 / robot_localization use).
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        fix.pose.covariance[static_cast<std::size_t>(6 * r + c)] =
            r < 3 && c < 3 ? a.covariance(r, c) : (r == c ? kUnknownVariance : 0.0);
    fix_pub_.publish(fix);
    ++fixes_published_;
    ROS_INFO_THROTTLE(10.0,
                      "cylinder_detector: fix from %zu points, correction (%.1f, %.1f) cm along "
                      "%d direction(s), RMS %.1f cm (%u of %u clouds)",
                      a.points, 100.0 * correction_m.x(), 100.0 * correction_m.y(),
                      a.observed_directions, 100.0 * a.rms_m, fixes_published_, clouds_tracked_);
  }

  static bool hasXyz(const sensor_msgs::PointCloud2& msg)
  {
    int found = 0;
    for (const auto& field : msg.fields)
    {
      if ((field.name == "x" || field.name == "y" || field.name == "z") &&
          field.datatype == sensor_msgs::PointField::FLOAT32)
        ++found;
    }
    return found == 3;
  }

  bool onAccept(AcceptCandidate::Request& req, AcceptCandidate::Response& res)
  {
    if (accepted_)
    {
      res.message = "candidate " + std::to_string(candidate_.id) + " already accepted";
      return true;
    }
    if (req.id != 0 && req.id != candidate_.id)
    {
      res.message = "candidate " + std::to_string(req.id) + " is no longer shown (now " +
                    std::to_string(candidate_.id) + "): nothing sent";
      return true;
    }
    const double standoff_m = req.standoff != 0.0 ? req.standoff : candidate_.default_standoff;
    tracked_ = candidate_;
    SetSurface srv;
    const std::string error =
        ros_glue::toSetSurfaceRequest(candidate_, standoff_m, params_, &srv.request);
    if (!error.empty())
    {
      res.message = error + ": nothing sent";
      return true;
    }
    if (params_.accept_sets_surface)
    {
      std::string answer;
      res.success = controller_->setSurface(srv.request, &answer, params_.set_surface_timeout_s);
      res.message = params_.controller_node + ": " + answer;
    }
    else
    {
      // An anchor: the planned surface stays, the structure only holds the localization.
      res.success = anchor(standoff_m, &res.message);
    }
    if (res.success)
    {
      accepted_ = true;
      publish(params_.accept_sets_surface ? "accepted (stand-off " + std::to_string(standoff_m) +
                                                " m): " + candidate_.status
                                          : "anchored: " + candidate_.status);
      if (params_.track_accepted_structure)
      {
        SurfaceCandidate seen = candidate_;
        if (!params_.accept_sets_surface && params_.anchor_parallel_to_plan &&
            tracked_.type == SurfaceCandidate::TYPE_PLANE)
          turnToPlan(&seen);
        if (params_.reference_facade_on_detection && tracked_.type == SurfaceCandidate::TYPE_PLANE)
          referenceFacade(seen);
        tracker_ = std::make_unique<detection::StructureTracker>(
            ros_glue::toStructureTracker(tracked_, params_.tracker));
        ROS_INFO("cylinder_detector: tracking the accepted structure: position fixes on %s",
                 fix_pub_.getTopic().c_str());
      }
    }
    ROS_INFO("cylinder_detector: accept of candidate %u: %s", candidate_.id, res.message.c_str());
    return true;
  }

  // The anchored facade (tracked_, and `seen`, the candidate as detected) turned to face along
  // the planned plane's normal: the controller's surface in use (it writes it under
  // <controller_node>/surface).
  void turnToPlan(SurfaceCandidate* seen)
  {
    control::SurfaceSpec plan;
    try
    {
      plan = ros_glue::readSurfaceSpec(
          ros_glue::ParamReader(ros::NodeHandle(params_.controller_node)), "surface");
    }
    catch (const std::exception& e)
    {
      ROS_WARN(
          "cylinder_detector: anchor_parallel_to_plan: no planned surface under %s/surface "
          "(%s): the facade keeps its seen heading",
          params_.controller_node.c_str(), e.what());
      return;
    }
    if (plan.type != control::SurfaceType::kPlane)
    {
      ROS_WARN(
          "cylinder_detector: anchor_parallel_to_plan: the controller's surface is not a "
          "plane: the facade keeps its seen heading");
      return;
    }
    const Eigen::Vector3d normal = plan.u1.cross(plan.u2);  // from the structure to the MAV
    const double max_angle_rad = params_.plan_max_angle_deg * M_PI / 180.0;
    std::string reason;
    const SurfaceCandidate turned = ros_glue::parallelTo(tracked_, normal, max_angle_rad, &reason);
    if (!reason.empty())
    {
      ROS_WARN("cylinder_detector: anchor_parallel_to_plan: %s: the facade keeps its seen heading",
               reason.c_str());
      return;
    }
    const double turn_deg =
        std::atan2(tracked_.normal.x * turned.normal.y - tracked_.normal.y * turned.normal.x,
                   tracked_.normal.x * turned.normal.x + tracked_.normal.y * turned.normal.y) *
        180.0 / M_PI;
    tracked_ = turned;
    *seen = ros_glue::parallelTo(*seen, normal, max_angle_rad, &reason);
    ROS_INFO(
        "cylinder_detector: the anchored facade turned %.2f deg about its centre to face "
        "along the planned plane",
        turn_deg);
  }

  // The accepted facade moved to where the tracker places it in the cloud it was detected in.
  // Anchored on the plan, the plan says where its front is, and the facade is placed from there
  // by how far the tracker's fit lies from the cloud's front layer (then by the median over the
  // views to come: refineFacadeReference); the detector's plane may lie on any of the relief's
  // layers (on the mezzanine's front from one hover, on its columns, 7.5 cm behind its beam).
  // Where it was seen, the facade is where the fit lies in that cloud: its front would come from
  // one view's front layer, whose error is no smaller than the fit's.
  void referenceFacade(const SurfaceCandidate& seen)
  {
    std::vector<Eigen::Vector3d> cloud_M;
    cloud_M.reserve(candidate_cloud_M_.size());
    for (const pcl::PointXYZ& p : candidate_cloud_M_)
      cloud_M.emplace_back(p.x, p.y, p.z);
    pcl::PointCloud<pcl::PointXYZ>().swap(candidate_cloud_M_);  // not needed after the Accept
    double shift_m = 0.0, relief_m = 0.0;
    std::string reason;
    const SurfaceCandidate referenced =
        ros_glue::referencedOnCloud(tracked_, seen, cloud_M, candidate_sensor_M_, params_.tracker,
                                    &shift_m, &reason, &relief_m);
    if (!reason.empty() || !std::isfinite(relief_m))
    {
      ROS_WARN(
          "cylinder_detector: the facade tracked where it was %s: its detection cloud gave no "
          "alignment (%s)",
          anchored_on_plan_ ? "anchored" : "detected", reason.c_str());
      return;
    }
    if (!anchored_on_plan_)
    {
      tracked_ = referenced;
      ROS_INFO(
          "cylinder_detector: the facade tracked %.1f cm %s the detected plane (where the tracker "
          "places it in its detection cloud of %zu points)",
          100.0 * std::abs(shift_m), shift_m >= 0.0 ? "in front of" : "behind", cloud_M.size());
      return;
    }
    front_ = tracked_;
    tracked_ = ros_glue::movedAlongNormal(front_, relief_m);
    reference_ = std::make_unique<detection::FacadeReference>(
        static_cast<std::size_t>(params_.reference_facade_views),
        params_.reference_facade_spacing_m);
    reference_->add(relief_m, candidate_sensor_M_);
    ROS_INFO(
        "cylinder_detector: the facade tracked %.1f cm %s its planned front (where the tracker's "
        "fit lies from the front layer of its detection cloud of %zu points; %.1f cm %s the "
        "detected plane)",
        100.0 * std::abs(relief_m), relief_m >= 0.0 ? "in front of" : "behind", cloud_M.size(),
        100.0 * std::abs(shift_m), shift_m >= 0.0 ? "in front of" : "behind");
  }

  // One more view's offset of the tracker's fit from its front layer, seen from `sensor_M`:
  // the tracked facade moves to the reference's median from its front.
  void refineFacadeReference(double relief_offset_m, const Eigen::Vector3d& sensor_M)
  {
    if (!reference_ || !reference_->add(relief_offset_m, sensor_M))
      return;
    const double offset_m = reference_->offset_m();
    tracked_ = ros_glue::movedAlongNormal(front_, offset_m);
    tracker_ = std::make_unique<detection::StructureTracker>(
        ros_glue::toStructureTracker(tracked_, params_.tracker));
    ROS_INFO(
        "cylinder_detector: the facade's reference over %zu of %d views: the relief's fit %.1f "
        "cm %s the front (median; this view's %.1f cm)",
        reference_->views(), params_.reference_facade_views, 100.0 * std::abs(offset_m),
        offset_m >= 0.0 ? "in front of" : "behind", 100.0 * relief_offset_m);
  }

  // Accept without a new surface. With anchor_on_plan and a facade, the structure to track is
  // placed where the planned plane (the controller's, which the MAV flies) says it is,
  // standoff_m behind it: the drift of the estimate since take-off is then corrected too, not
  // only held. Refused, with nothing anchored, off a planned plane or when the facade is farther
  // from its planned place than a fix may correct (the plan's stand-off would be wrong).
  bool anchor(double standoff_m, std::string* message)
  {
    if (!params_.anchor_on_plan || candidate_.type != SurfaceCandidate::TYPE_PLANE)
    {
      *message = "anchored on the structure where it was seen, the surface unchanged";
      return true;
    }
    if (!on_plane_)
    {
      *message =
          "anchor_on_plan: the MAV is not on a planned plane surface (the controller's "
          "status): nothing anchored";
      return false;
    }
    double shift_m = 0.0;
    const SurfaceCandidate planned =
        ros_glue::anchoredOnPlan(candidate_, reference_M_, standoff_m, &shift_m);
    std::ostringstream out;
    out.precision(3);
    if (std::abs(shift_m) > params_.tracker.max_correction_m)
    {
      out << "anchor_on_plan: the facade is " << 100.0 * std::abs(shift_m)
          << " cm from where the planned plane puts it (" << standoff_m
          << " m behind it), more than a fix may correct (tracker/max_correction_m "
          << 100.0 * params_.tracker.max_correction_m
          << " cm): nothing anchored; check the stand-off";
      *message = out.str();
      return false;
    }
    tracked_ = planned;
    anchored_on_plan_ = true;
    out << "anchored on the plan: the facade seen " << 100.0 * shift_m
        << " cm off its planned place along its normal (the drift since take-off), the surface "
           "unchanged";
    *message = out.str();
    return true;
  }

  bool onReject(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    if (accepted_)
    {
      res.message = "candidate " + std::to_string(candidate_.id) +
                    " already accepted: reject it by setting another surface";
      return true;
    }
    const std::uint32_t id = candidate_.id;
    candidate_ = SurfaceCandidate();
    candidate_.header.frame_id = params_.map_frame;
    candidate_.header.stamp = last_stamp_;
    candidate_.id = id + 1;
    clearAccumulation();
    publish("candidate " + std::to_string(id) + " rejected by the operator: detecting again");
    res.success = true;
    res.message = "candidate " + std::to_string(id) + " rejected; the surface is unchanged";
    ROS_INFO("cylinder_detector: %s", res.message.c_str());
    return true;
  }

  void clearAccumulation()
  {
    cloud_M_.clear();
    frames_ = 0;
  }

  void publish(const std::string& status)
  {
    candidate_.status = status;
    candidate_pub_.publish(candidate_);
    markers_pub_.publish(ros_glue::toMarkers(candidate_, params_));
  }

  // The variance of what a fix does not measure (its orientation).
  static constexpr double kUnknownVariance = 1e6;

  const ros_glue::CylinderDetectorParams params_;
  const detection::StructureDetector detector_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher candidate_pub_;
  ros::Publisher markers_pub_;
  ros::Subscriber points_sub_;
  ros::Subscriber status_sub_;
  ros::ServiceServer accept_srv_;
  ros::ServiceServer reject_srv_;
  ros::Publisher fix_pub_;
  std::unique_ptr<detection::StructureTracker> tracker_;  // after Accept
  std::uint32_t clouds_tracked_ = 0;
  std::uint32_t fixes_published_ = 0;
  std::unique_ptr<ros_glue::MissionActionClient> controller_;
  pcl::PointCloud<pcl::PointXYZ> cloud_M_;
  Eigen::Vector3d sensor_M_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d forward_M_ = Eigen::Vector3d::UnitX();
  ros::Time last_stamp_;
  int frames_ = 0;
  bool on_ground_ = true;    // until the controller says otherwise (none on a bench test)
  bool on_surface_ = false;  // in flight, on the surface (the controller's status)
  bool on_plane_ = false;    // on a plane surface (anchor_on_plan)
  Eigen::Vector3d reference_M_ = Eigen::Vector3d::Zero();  // the controller's reference
  bool accepted_ = false;
  SurfaceCandidate candidate_;
  pcl::PointCloud<pcl::PointXYZ> candidate_cloud_M_;  // the facade candidate's detection cloud
  Eigen::Vector3d candidate_sensor_M_ = Eigen::Vector3d::Zero();
  SurfaceCandidate tracked_;       // the accepted structure, as tracked (anchor_on_plan: moved)
  bool anchored_on_plan_ = false;  // tracked_ placed by the plan (anchor_on_plan)
  // A facade referenced on its views (reference_facade_views): where its front is, and the
  // offsets of the tracker's fit from it measured so far.
  SurfaceCandidate front_;
  std::unique_ptr<detection::FacadeReference> reference_;
};

}  // namespace surface_teleop

int main(int argc, char** argv)
{
  ros::init(argc, argv, "cylinder_detector");
  // Held outside the try: destroying the last NodeHandle shuts roscpp and its logging down,
  // which would swallow the fatal message below.
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try
  {
    surface_teleop::CylinderDetectorNode node(nh, private_nh);
    ros::spin();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("cylinder_detector: %s", e.what());
    return 1;
  }
  return 0;
}
