# detection area (issue 9 part 2): the pillar (square or round) and facade detector on the stereo
# cloud before take-off (paper Section III), the cylinder_detector node, their tests.
find_package(PCL 1.10 REQUIRED COMPONENTS common filters features kdtree search sample_consensus
             segmentation)

surface_teleop_core_library(detection SOURCES src/detection/front_layer.cpp
                                            src/detection/structure_detector.cpp
                                            src/detection/structure_tracker.cpp
                            LIBS ${PCL_LIBRARIES} INCLUDES ${PCL_INCLUDE_DIRS})

surface_teleop_unit_test(detection_front_layer_test
                         SOURCES test/unit/detection_front_layer_test.cpp
                         LIBS surface_teleop_detection)

surface_teleop_unit_test(detection_structure_detector_test
                         SOURCES test/unit/detection_structure_detector_test.cpp
                         LIBS surface_teleop_detection)

surface_teleop_unit_test(detection_structure_tracker_test
                         SOURCES test/unit/detection_structure_tracker_test.cpp
                         LIBS surface_teleop_detection)

# On pairs rendered by the simulator's camera and matched by the stereo_depth node's matcher:
# the detector on the missions' scenes (scenes), the structure tracker's fixes along the plane
# and cylinder missions (fixes).
foreach(rendered scenes fixes)
  surface_teleop_unit_test(detection_rendered_${rendered}_test
                           SOURCES test/unit/detection_rendered_${rendered}_test.cpp
                           LIBS surface_teleop_detection surface_teleop_sim surface_teleop_vision)
  if(TARGET detection_rendered_${rendered}_test)
    target_compile_definitions(detection_rendered_${rendered}_test PRIVATE
                               SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()

# The cylinder_detector node and its ROS glue.
surface_teleop_ros_library(surface_teleop_detection_ros
  SOURCES src/ros/detection_cylinder_detector.cpp
  LIBS surface_teleop_ros surface_teleop_detection)
surface_teleop_node(cylinder_detector SOURCES src/nodes/cylinder_detector_node.cpp
                    LIBS surface_teleop_detection_ros surface_teleop_command_link_ros)

# On the ground in the simulated warehouse (candidate, accuracy, Reject, Accept), and in a scene
# without a pillar (no candidate).
surface_teleop_rostest_script(cylinder_detector
                              DEPENDS cylinder_detector surface_controller m100_sim stereo_depth
                                      ground_truth_localization)
# The scene without a pillar; with the rviz area its variant with the operator panel runs
# instead (cmake/rviz.cmake).
if(SURFACE_TELEOP_AREAS AND NOT "rviz" IN_LIST SURFACE_TELEOP_AREAS)
  surface_teleop_rostest_script(cylinder_detector ARGS expect:=none test_scene:=no_pillar
                                DEPENDS cylinder_detector surface_controller m100_sim stereo_depth
                                        ground_truth_localization)
endif()

# Accuracy and steadiness over independent detections on rendered scenes, beside PCL's plain
# cylinder fit (bench/detector_bench.cpp).
# It renders its scenes: with the sim and vision areas only (their fragments come later).
if(NOT SURFACE_TELEOP_AREAS OR ("sim" IN_LIST SURFACE_TELEOP_AREAS AND
                                "vision" IN_LIST SURFACE_TELEOP_AREAS))
  surface_teleop_benchmark(detector SOURCES bench/detector_bench.cpp
                           LIBS surface_teleop_detection surface_teleop_sim surface_teleop_vision)
  target_compile_definitions(bench_detector PRIVATE
                             SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
