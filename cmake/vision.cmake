# vision area: stereo camera model, ELAS-style dense matcher (Geiger et al., ACCV 2010),
# synthetic stereo pairs; the stereo_depth node; their tests and the depth benchmark.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)

# The matcher's sources on their own: the depth benchmark compiles them a second time.
set(SURFACE_TELEOP_ELAS_SOURCES
    src/vision/elas_descriptor.cpp src/vision/elas_support.cpp src/vision/elas_prior.cpp
    src/vision/elas_dense.cpp src/vision/elas_postprocess.cpp src/vision/elas_matcher.cpp)
surface_teleop_core_library(vision
  SOURCES ${SURFACE_TELEOP_ELAS_SOURCES} src/vision/stereo_camera.cpp
          src/vision/synthetic_stereo.cpp src/vision/disparity_metrics.cpp
  LIBS opencv_core opencv_imgproc
  INCLUDES ${OpenCV_INCLUDE_DIRS})
# The matcher's inner loops are written for the vectoriser and intrinsics: full optimisation
# whatever the build type. The default build targets x86-64-v3 (AVX2, FMA): the paper's NUC7i7
# has AVX2 and no AVX-512, so the default binary runs there and is the one the benchmarks
# measure. SURFACE_TELEOP_VISION_NATIVE compiles for the build machine's CPU instead (AVX-512
# where it has it), which makes the binary specific to that CPU.
option(SURFACE_TELEOP_VISION_NATIVE "Compile the vision library for the build machine's CPU" OFF)
if(SURFACE_TELEOP_VISION_NATIVE)
  set(SURFACE_TELEOP_VISION_ARCH -march=native)
else()
  set(SURFACE_TELEOP_VISION_ARCH -march=x86-64-v3)
endif()
# -Wno-maybe-uninitialized: GCC 12's own AVX-512 intrinsic headers trip it (their
# _mm512_undefined_* placeholders), a false positive that would bury real warnings.
# -fno-trapping-math: without it GCC will not turn the float comparisons of the branch-free
# post-processing loops into vector selects (a comparison may raise an FP exception, which
# nothing here tests); the values computed are the same.
set(SURFACE_TELEOP_VISION_FLAGS -O3 -fno-trapping-math -Wno-maybe-uninitialized)
target_compile_options(surface_teleop_vision PRIVATE ${SURFACE_TELEOP_VISION_FLAGS}
                       ${SURFACE_TELEOP_VISION_ARCH})

# Loaders of the real pairs with ground truth (Motorcycle, Aloe), for the tests and the
# benchmark only: they read PNG/JPEG and .npz files, which the on-board library does not need.
find_package(ZLIB REQUIRED)
surface_teleop_core_library(vision_datasets
  SOURCES src/vision/stereo_datasets.cpp
  LIBS opencv_core opencv_imgproc opencv_imgcodecs ZLIB::ZLIB
  INCLUDES ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(surface_teleop_vision_datasets
                           PRIVATE SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

surface_teleop_unit_test(vision_elas_matcher_test
  SOURCES test/unit/vision_elas_matcher_test.cpp LIBS surface_teleop_vision)
surface_teleop_unit_test(vision_stereo_camera_test
  SOURCES test/unit/vision_stereo_camera_test.cpp LIBS surface_teleop_vision)
surface_teleop_unit_test(vision_elas_triangulation_test
  SOURCES test/unit/vision_elas_triangulation_test.cpp LIBS surface_teleop_vision)
surface_teleop_unit_test(vision_disparity_metrics_test
  SOURCES test/unit/vision_disparity_metrics_test.cpp LIBS surface_teleop_vision)
# On the real pairs: Motorcycle (python3-skimage) and Aloe (scripts/fetch_aloe.sh into
# .ws/data/aloe, or $SURFACE_TELEOP_ALOE_DIR); each test skips with the reason when its files
# are absent.
surface_teleop_unit_test(vision_stereo_datasets_test
  SOURCES test/unit/vision_stereo_datasets_test.cpp
  LIBS surface_teleop_vision surface_teleop_vision_datasets)

# The depth benchmark times the matcher as the default build compiles it and as
# -march=native compiles it, in one run: the same sources, built a second time into a static
# library whose symbols live in another inline namespace (SURFACE_TELEOP_ELAS_BUILD, see
# elas_matcher.h), each reached through bench/depth_bench_elas.cpp compiled with it.
add_library(surface_teleop_vision_elas_native STATIC EXCLUDE_FROM_ALL
            ${SURFACE_TELEOP_ELAS_SOURCES} bench/depth_bench_elas.cpp)
target_include_directories(surface_teleop_vision_elas_native
                           PRIVATE ${PROJECT_SOURCE_DIR}/include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(surface_teleop_vision_elas_native PUBLIC opencv_core opencv_imgproc)
target_compile_options(surface_teleop_vision_elas_native
                       PRIVATE ${SURFACE_TELEOP_VISION_FLAGS} -march=native)
target_compile_definitions(surface_teleop_vision_elas_native
                           PRIVATE SURFACE_TELEOP_ELAS_BUILD=native_build
                                   DEPTH_BENCH_ELAS_BUILD=nativeElasBuild
                                   DEPTH_BENCH_ELAS_FLAGS="-march=native")
add_library(bench_depth_elas_default STATIC EXCLUDE_FROM_ALL bench/depth_bench_elas.cpp)
target_link_libraries(bench_depth_elas_default PUBLIC surface_teleop_vision)
string(REPLACE ";" " " SURFACE_TELEOP_VISION_ARCH_TEXT "${SURFACE_TELEOP_VISION_ARCH}")
target_compile_definitions(bench_depth_elas_default
                           PRIVATE DEPTH_BENCH_ELAS_BUILD=defaultElasBuild
                                   DEPTH_BENCH_ELAS_FLAGS="${SURFACE_TELEOP_VISION_ARCH_TEXT}")
surface_teleop_benchmark(depth
  SOURCES bench/depth_bench.cpp bench/depth_bench_map.cpp
  LIBS bench_depth_elas_default surface_teleop_vision_elas_native surface_teleop_vision
       surface_teleop_vision_datasets surface_teleop_sim surface_teleop_mapping_testing
       opencv_calib3d opencv_imgcodecs)
# It also measures on frames of the simulator's warehouse (config/scenes/warehouse.yaml), and
# the mapper's TSDF (mapping area) on a pass along the wagon.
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
  LIBS surface_teleop_vision_ros surface_teleop_image_ros opencv_imgproc
  DEPENDS stereo_depth)
