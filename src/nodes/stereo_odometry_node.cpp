// stereo_odometry: eVO-style stereo visual odometry on the rectified pair; publishes
// /vo/odometry (base_link in map) and ~status. See doc/stereo_odometry.md.
#include "surface_teleop/ros/odometry_stereo_odometry.h"
#include "surface_teleop/ros/param_reader.h"

#include <ros/ros.h>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "stereo_odometry");
  // Held outside the try: destroying the last NodeHandle shuts roscpp and its logging down,
  // which would swallow the fatal message below.
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try
  {
    surface_teleop::ros_glue::StereoOdometryNode node(nh, private_nh);
    ros::AsyncSpinner spinner(1);
    spinner.start();
    node.run();
  }
  catch (const surface_teleop::ros_glue::ParameterError& error)
  {
    ROS_FATAL("stereo_odometry: %s", error.what());
    return 1;
  }
  return 0;
}
