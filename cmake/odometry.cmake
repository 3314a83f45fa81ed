# odometry area: eVO-style stereo visual odometry (Sanfourche et al., IROS 2013), its
# trajectory tools, the stereo_odometry node, tests and the vo benchmark.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d video calib3d)

surface_teleop_core_library(odometry
  SOURCES src/odometry/stereo_odometry.cpp src/odometry/pose_refinement.cpp
          src/odometry/trajectory.cpp src/odometry/window_adjustment.cpp
  LIBS surface_teleop_vision opencv_core opencv_imgproc opencv_features2d opencv_video
       opencv_calib3d
  INCLUDES ${OpenCV_INCLUDE_DIRS})
# The VO runs on every 20 Hz pair on one core of the NUC (AVX2, no AVX-512): full
# optimisation whatever the build type, portable instruction set.
# Eigen's fixed-size members (Isometry3d, 6x6 covariances) must keep the 16-byte alignment of
# the SSE2 code that includes the same headers (nodes, tests): AVX alone would make it 32 and
# break the class layout across the library's boundary.
target_compile_options(surface_teleop_odometry PRIVATE -O3 -march=x86-64-v3)
target_compile_definitions(surface_teleop_odometry PRIVATE EIGEN_MAX_ALIGN_BYTES=16)

surface_teleop_unit_test(odometry_stereo_odometry_test
  SOURCES test/unit/odometry_stereo_odometry_test.cpp LIBS surface_teleop_odometry surface_teleop_sim)
if(TARGET odometry_stereo_odometry_test)
  target_compile_definitions(odometry_stereo_odometry_test PRIVATE
                             SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
surface_teleop_unit_test(odometry_window_adjustment_test
  SOURCES test/unit/odometry_window_adjustment_test.cpp LIBS surface_teleop_odometry)
surface_teleop_unit_test(odometry_trajectory_test
  SOURCES test/unit/odometry_trajectory_test.cpp LIBS surface_teleop_odometry)

# Renders the sequences itself: several minutes, see bench/vo_bench.cpp.
surface_teleop_benchmark(vo SOURCES bench/vo_bench.cpp
                         LIBS surface_teleop_odometry surface_teleop_sim)
target_compile_definitions(bench_vo PRIVATE SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The stereo_odometry node: camera model from camera_info (the vision glue's helpers),
# extrinsic from tf2, pair synchronised by message_filters.
find_package(message_filters REQUIRED)
surface_teleop_ros_library(surface_teleop_odometry_ros
  SOURCES src/ros/odometry_stereo_odometry.cpp
  LIBS surface_teleop_ros surface_teleop_vision_ros surface_teleop_odometry opencv_imgproc
       ${message_filters_LIBRARIES})
target_include_directories(surface_teleop_odometry_ros PUBLIC ${message_filters_INCLUDE_DIRS})
surface_teleop_node(stereo_odometry SOURCES src/nodes/stereo_odometry_node.cpp
                    LIBS surface_teleop_odometry_ros)
# Its checker renders the pairs itself (the simulator's renderer) and is the estimator.
find_package(roslib REQUIRED)
surface_teleop_rostest(stereo_odometry_node
  SOURCES test/ros/stereo_odometry_node.cpp
  LIBS surface_teleop_sim surface_teleop_image_ros ${roslib_LIBRARIES}
  DEPENDS stereo_odometry)
