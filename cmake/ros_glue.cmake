# ROS glue shared by the nodes: parameters -> Config, messages <-> core types, markers. The
# parameter reader alone for the nodes that must not see the controller (flight_evaluator).
surface_teleop_ros_library(surface_teleop_params_ros SOURCES src/ros/param_reader.cpp)
surface_teleop_ros_library(surface_teleop_ros SOURCES src/ros/controller_conversions.cpp
                           LIBS surface_teleop_params_ros surface_teleop_control)

# cv::Mat -> sensor_msgs/Image, for the simulated camera and the image nodes' tests.
find_package(OpenCV REQUIRED COMPONENTS core)
surface_teleop_ros_library(surface_teleop_image_ros SOURCES src/ros/image_conversions.cpp
                           LIBS opencv_core)
target_include_directories(surface_teleop_image_ros PUBLIC ${OpenCV_INCLUDE_DIRS})

# The controller verifies the command link (its glue is in cmake/teleop.cmake).
surface_teleop_node(surface_controller SOURCES src/nodes/surface_controller_node.cpp
                    LIBS surface_teleop_command_link_ros surface_teleop_ros surface_teleop_control)

surface_teleop_rostest(surface_controller_node_test
                       SOURCES test/ros/surface_controller_node_test.cpp
                       LIBS surface_teleop_command_link_ros surface_teleop_ros surface_teleop_control
                       DEPENDS surface_controller)

catkin_install_python(PROGRAMS scripts/scripted_operator scripts/flight_report.py scripts/command_key
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/command_auth.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Every program the project starts is installed by scripts/apt-packages.txt.
surface_teleop_rostest_script(installed_programs)
