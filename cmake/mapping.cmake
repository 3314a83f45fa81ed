# mapping area: voxel-hashed TSDF (Niessner et al. 2013), incremental marching cubes, PLY and
# OctoMap export; the tsdf_mapper node; their tests and the mapping benchmark (against OctoMap
# and Open3D on the same frames).
find_package(octomap REQUIRED)
# Only PCL's marching-cubes case tables are used (a header): no PCL library is linked.
find_package(PCL REQUIRED COMPONENTS common)

surface_teleop_core_library(mapping
  SOURCES src/mapping/tsdf_map.cpp src/mapping/block_mesher.cpp src/mapping/map_export.cpp
  LIBS ${OCTOMAP_LIBRARIES}
  INCLUDES ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(surface_teleop_mapping PRIVATE ${PCL_INCLUDE_DIRS})
# Integration and meshing run on every depth frame on one core of the NUC (AVX2, no AVX-512):
# full optimisation whatever the build type, portable instruction set. Fixed-size Eigen members
# (the Isometry3d arguments) keep the SSE alignment in every translation unit that includes the
# headers, whatever its instruction set.
target_compile_options(surface_teleop_mapping PRIVATE -O3 -march=x86-64-v3)
target_compile_definitions(surface_teleop_mapping PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)

# The warehouse frames along the cylinder mission's orbit and the mesh's accuracy against the
# simulated scene, for the tests, the benchmark and the flight report (simulation only).
surface_teleop_core_library(mapping_testing SOURCES src/mapping/mapping_evaluation.cpp
                            LIBS surface_teleop_mapping surface_teleop_sim surface_teleop_vision)
target_compile_options(surface_teleop_mapping_testing PRIVATE -O3)
# The flight report's map figures: a saved mesh against the scene along the flown trajectory.
add_executable(map_accuracy src/tools/map_accuracy.cpp)
target_link_libraries(map_accuracy surface_teleop_mapping_testing)
set_target_properties(map_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS map_accuracy RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
surface_teleop_unit_test(mapping_evaluation_test SOURCES test/unit/mapping_evaluation_test.cpp
                         LIBS surface_teleop_mapping_testing)
if(TARGET mapping_evaluation_test)
  target_compile_definitions(mapping_evaluation_test PRIVATE
                             SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

surface_teleop_unit_test(mapping_tsdf_test SOURCES test/unit/mapping_tsdf_test.cpp
                         LIBS surface_teleop_mapping)
surface_teleop_unit_test(mapping_warehouse_test SOURCES test/unit/mapping_warehouse_test.cpp
                         LIBS surface_teleop_mapping_testing)
if(TARGET mapping_warehouse_test)
  target_compile_definitions(mapping_warehouse_test PRIVATE
                             SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The peers, on the same frames: OctoMap's insertPointCloud and Open3D's ScalableTSDFVolume
# (libopen3d-dev), both held to one thread.
find_package(Open3D QUIET)
find_package(OpenMP REQUIRED)
if(Open3D_FOUND)
  surface_teleop_benchmark(mapping SOURCES bench/mapping_bench.cpp
                           LIBS surface_teleop_mapping_testing Open3D::Open3D OpenMP::OpenMP_CXX)
  target_compile_definitions(bench_mapping PRIVATE
                             SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(WARNING "libopen3d-dev not found: bench_mapping is not built")
endif()

# The tsdf_mapper node and its ROS glue; its rostest flies nothing: the simulated M100 stands
# in front of the pillar with ground-truth localization, stereo_depth feeds the mapper.
surface_teleop_ros_library(surface_teleop_mapping_ros SOURCES src/ros/mapping_tsdf_mapper.cpp
                           LIBS surface_teleop_ros surface_teleop_mapping)
surface_teleop_node(tsdf_mapper SOURCES src/nodes/tsdf_mapper_node.cpp
                    LIBS surface_teleop_mapping_ros)
surface_teleop_rostest_script(tsdf_mapper_node DEPENDS tsdf_mapper m100_sim stereo_depth
                              ground_truth_localization)
