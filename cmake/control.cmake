# control: surfaces, input shaping, velocity filter, state feedback, yaw, mission (paper Sec. II)
surface_teleop_core_library(control SOURCES
  src/control/surface.cpp
  src/control/cylinder_surface.cpp
  src/control/plane_surface.cpp
  src/control/tunnel_surface.cpp
  src/control/input_shaping.cpp
  src/control/velocity_filter.cpp
  src/control/state_feedback.cpp
  src/control/yaw_controller.cpp
  src/control/command_guard.cpp
  src/control/failsafe_monitor.cpp
  src/control/disturbance_observer.cpp
  src/control/state_predictor.cpp
  src/control/response_identifier.cpp
  src/control/surface_controller.cpp)

surface_teleop_unit_test(control_surfaces_test SOURCES test/unit/control_surfaces_test.cpp
                         LIBS surface_teleop_control)
surface_teleop_unit_test(control_velocity_filter_test
                         SOURCES test/unit/control_velocity_filter_test.cpp
                         LIBS surface_teleop_control)
surface_teleop_unit_test(control_feedback_test SOURCES test/unit/control_feedback_test.cpp
                         LIBS surface_teleop_control)
surface_teleop_unit_test(control_disturbance_observer_test
                         SOURCES test/unit/control_disturbance_observer_test.cpp
                         LIBS surface_teleop_control)
surface_teleop_unit_test(control_state_predictor_test
                         SOURCES test/unit/control_state_predictor_test.cpp
                         LIBS surface_teleop_control)
surface_teleop_unit_test(control_response_identifier_test
                         SOURCES test/unit/control_response_identifier_test.cpp
                         LIBS surface_teleop_control)
surface_teleop_unit_test(control_mission_test SOURCES test/unit/control_mission_test.cpp
                         LIBS surface_teleop_control)

surface_teleop_benchmark(controller SOURCES bench/controller_bench.cpp
                         LIBS surface_teleop_control benchmark::benchmark)
surface_teleop_unit_test(control_failsafe_test SOURCES test/unit/control_failsafe_test.cpp
                         LIBS surface_teleop_control)
