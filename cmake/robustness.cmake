# robustness: the paper's three missions flown in-process (sim core + controller core + the
# scripted operator's script, no ROS), fast enough for many seeds; the bench draws the vehicle's
# parameters in documented ranges (doc/benchmarks.md, "Robustness").
find_package(yaml-cpp REQUIRED)
surface_teleop_core_library(robustness SOURCES src/robustness/closed_loop_mission.cpp
                            LIBS surface_teleop_sim surface_teleop_control surface_teleop_evaluation yaml-cpp)
target_compile_definitions(surface_teleop_robustness PUBLIC
                           SURFACE_TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

surface_teleop_unit_test(robustness_closed_loop_test
                         SOURCES test/unit/robustness_closed_loop_test.cpp
                         LIBS surface_teleop_robustness)

surface_teleop_benchmark(robustness SOURCES bench/robustness_bench.cpp
                         LIBS surface_teleop_robustness)
