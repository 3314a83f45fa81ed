# evaluation area: the flight evaluator's own geometry of the surfaces and surface-file parser
# (written apart from src/control, so that a bug there shows instead of cancelling out), the
# tunnel's crossing count, and the flight_evaluator node (ARCHITECTURE.md, section 7).
find_package(yaml-cpp REQUIRED)
surface_teleop_core_library(evaluation SOURCES
  src/evaluation/reference_surface.cpp
  src/evaluation/crossing_counter.cpp
  LIBS yaml-cpp)

surface_teleop_unit_test(evaluation_crossing_counter_test
                         SOURCES test/unit/evaluation_crossing_counter_test.cpp
                         LIBS surface_teleop_evaluation)
# Compares the evaluator's geometry with the controller's: the only place both are linked.
surface_teleop_unit_test(evaluation_reference_surface_test
                         SOURCES test/unit/evaluation_reference_surface_test.cpp
                         LIBS surface_teleop_evaluation surface_teleop_control yaml-cpp)
if(TARGET evaluation_reference_surface_test)
  target_compile_definitions(evaluation_reference_surface_test PRIVATE
                             SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The node reads parameters with the shared reader, nothing of the controller.
surface_teleop_node(flight_evaluator SOURCES src/nodes/flight_evaluator_node.cpp
                    LIBS surface_teleop_params_ros surface_teleop_evaluation)
