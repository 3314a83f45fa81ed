# rviz: the ground station's monitoring (issue 5 sections 2 and 3): the operator panel plugin,
# the rviz screenshot test under Xvfb, and the two-host (network namespaces) link test.
# rviz pulls in Debian's pluginlib, whose ament hooks run a Python found by FindPython3: make it
# the interpreter catkin uses (the one with the ROS modules), not the first python3 on PATH.
if(NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE ${PYTHON_EXECUTABLE})
endif()
find_package(rviz REQUIRED)
find_package(Qt5 REQUIRED COMPONENTS Widgets)

# The header is listed so that AUTOMOC sees its Q_OBJECT (it is not next to the source).
surface_teleop_ros_library(surface_teleop_rviz_plugins SOURCES
  include/surface_teleop/rviz/operator_panel.h
  src/rviz/operator_panel.cpp
  LIBS surface_teleop_command_link_ros ${rviz_LIBRARIES} Qt5::Widgets)
target_include_directories(surface_teleop_rviz_plugins PRIVATE ${rviz_INCLUDE_DIRS})
set_target_properties(surface_teleop_rviz_plugins PROPERTIES AUTOMOC ON)
# Qt's "signals"/"slots" macros clash with Boost.Signals2 names seen through roscpp headers.
target_compile_definitions(surface_teleop_rviz_plugins PRIVATE QT_NO_KEYWORDS)

install(TARGETS surface_teleop_rviz_plugins LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES plugin_description.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# rviz under Xvfb with config/rviz/ground_station.rviz on a flying simulation.
surface_teleop_rostest_script(rviz_ground_station
                              DEPENDS surface_teleop_rviz_plugins surface_controller m100_sim
                                      ground_truth_localization)

# The detector without a pillar, the operator panel in rviz under Xvfb: it says so.
if(TARGET cylinder_detector)
  surface_teleop_rostest_script(cylinder_detector ARGS expect:=none test_scene:=no_pillar panel:=true
                                DEPENDS surface_teleop_rviz_plugins cylinder_detector
                                        surface_controller m100_sim stereo_depth
                                        ground_truth_localization)
endif()

# On-board side and ground station in two network namespaces joined by a veth pair (needs root).
surface_teleop_rostest_script(two_hosts
                              DEPENDS surface_controller m100_sim ground_truth_localization
                                      ground_station_joystick)
