# teleop: operator input on the ground station (issue 5 section 1): js_event and SBUS parsing,
# device readers that survive unplug, stick mapping (paper eq. (8), Fig. 6), link health;
# the command link's authentication (issue 11, HMAC-SHA256 by OpenSSL's libcrypto).
find_package(OpenSSL REQUIRED)
surface_teleop_core_library(teleop SOURCES
  src/teleop/js_event_parser.cpp
  src/teleop/device_stream.cpp
  src/teleop/sbus_decoder.cpp
  src/teleop/sbus_calibration.cpp
  src/teleop/serial_setup.cpp
  src/teleop/stick_mapper.cpp
  src/teleop/link_health.cpp
  src/teleop/joystick_source.cpp
  src/teleop/sbus_source.cpp
  src/teleop/keyboard_source.cpp
  src/teleop/command_auth.cpp
  LIBS OpenSSL::Crypto)

foreach(test teleop_js_test teleop_sbus_test teleop_mapper_test teleop_link_health_test
             teleop_keyboard_test teleop_fuzz_test teleop_command_auth_test)
  surface_teleop_unit_test(${test} SOURCES test/unit/${test}.cpp LIBS surface_teleop_teleop util)
endforeach()

# The command link's signer and verifier on the ROS side: used by the ground station, the
# controller (cmake/ros_glue.cmake), the operator panel and any other sender of actions.
surface_teleop_ros_library(surface_teleop_command_link_ros SOURCES
  src/ros/teleop_command_link.cpp
  LIBS surface_teleop_ros surface_teleop_teleop)

surface_teleop_ros_library(surface_teleop_teleop_ros SOURCES
  src/ros/teleop_params.cpp
  src/ros/teleop_ground_station.cpp
  LIBS surface_teleop_ros surface_teleop_command_link_ros surface_teleop_teleop)

surface_teleop_node(ground_station_joystick SOURCES src/nodes/ground_station_joystick_node.cpp
                    LIBS surface_teleop_teleop_ros)

foreach(test ground_station_joystick_js ground_station_joystick_sbus)
  surface_teleop_rostest(${test} SOURCES test/ros/${test}.cpp LIBS surface_teleop_teleop util
                         DEPENDS ground_station_joystick)
endforeach()
