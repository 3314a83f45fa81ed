# vision area: stereo camera model, ELAS-style dense matcher (Geiger et al., ACCV 2010),
# synthetic stereo pairs; the stereo_depth node; their tests and the depth benchmark.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)

surface_teleop_core_library(vision
  SOURCES src/vision/elas_descriptor.cpp src/vision/elas_support.cpp src/vision/elas_prior.cpp
          src/vision/elas_dense.cpp src/vision/elas_postprocess.cpp src/vision/elas_matcher.cpp
          src/vision/stereo_camera.cpp src/vision/synthetic_stereo.cpp
  LIBS opencv_core opencv_imgproc
  INCLUDES ${OpenCV_INCLUDE_DIRS})
# The matcher's inner loops are written for the vectoriser and intrinsics: full optimisation
# whatever the build type. The default build targets x86-64-v3 (AVX2, FMA): the paper's NUC7i7
# has AVX2 and no AVX-512, so the default binary runs there and is the one the benchmarks
# measure. SURFACE_TELEOP_VISION_NATIVE compiles for the build machine's CPU instead (AVX-512
# where it has it), which makes the binary specific to that CPU.
option(SURFACE_TELEOP_VISION_NATIVE "Compile the vision library for the build machine's CPU" OFF)
# -Wno-maybe-uninitialized: GCC 12's own AVX-512 intrinsic headers trip it (their
# _mm512_undefined_* placeholders), a false positive that would bury real warnings.
target_compile_options(surface_teleop_vision PRIVATE -O3 -Wno-maybe-uninitialized)
if(SURFACE_TELEOP_VISION_NATIVE)
  target_compile_options(surface_teleop_vision PRIVATE -march=native)
else()
  target_compile_options(surface_teleop_vision PRIVATE -march=x86-64-v3)
endif()

surface_teleop_unit_test(vision_elas_matcher_test
  SOURCES test/unit/vision_elas_matcher_test.cpp LIBS surface_teleop_vision)
surface_teleop_unit_test(vision_stereo_camera_test
  SOURCES test/unit/vision_stereo_camera_test.cpp LIBS surface_teleop_vision)

find_package(ZLIB REQUIRED)
surface_teleop_benchmark(depth
  SOURCES bench/depth_bench.cpp
  LIBS surface_teleop_vision surface_teleop_sim opencv_calib3d opencv_imgcodecs ZLIB::ZLIB)
# It also measures on frames of the simulator's warehouse (config/scenes/warehouse.yaml).
target_compile_definitions(bench_depth PRIVATE SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The stereo_depth node and its ROS glue (message_filters synchronises the pair).
find_package(message_filters REQUIRED)
surface_teleop_ros_library(surface_teleop_vision_ros
  SOURCES src/ros/vision_stereo_depth.cpp
  LIBS surface_teleop_ros surface_teleop_vision)
surface_teleop_node(stereo_depth
  SOURCES src/nodes/stereo_depth_node.cpp
  LIBS surface_teleop_vision_ros ${message_filters_LIBRARIES})
target_include_directories(stereo_depth PRIVATE ${message_filters_INCLUDE_DIRS})
surface_teleop_rostest(stereo_depth_node
  SOURCES test/ros/stereo_depth_node.cpp
  LIBS surface_teleop_vision_ros opencv_imgproc
  DEPENDS stereo_depth)
