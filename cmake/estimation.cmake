# estimation area: the error-state EKF state estimator (paper Section III), its synthetic test
# flight, the state_estimator node; their tests and the estimator benchmark.
surface_teleop_core_library(estimation SOURCES
  src/estimation/chi_square.cpp
  src/estimation/error_state_ekf.cpp
  src/estimation/state_estimator.cpp)
# The propagation runs at the IMU rate and is replayed for every late VO pose: full
# optimisation whatever the build type, for the NUC7i7's instruction set at most (AVX2, FMA).
target_compile_options(surface_teleop_estimation PRIVATE -O3 -march=x86-64-v3)
# Fixed-size Eigen members keep the SSE alignment in every translation unit, whatever its
# instruction set: AVX would raise it to 32 bytes in this library only and break the layout
# of FilterState shared with the nodes and tests.
target_compile_definitions(surface_teleop_estimation PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)

# The synthetic flight and its sensors (the simulator's IMU and height models), for the tests
# and the benchmark only.
surface_teleop_core_library(estimation_testing SOURCES src/estimation/synthetic_flight.cpp
                            LIBS surface_teleop_estimation surface_teleop_sim)
target_compile_options(surface_teleop_estimation_testing PRIVATE -O3)

foreach(test ekf state_estimator)
  surface_teleop_unit_test(estimation_${test}_test SOURCES test/unit/estimation_${test}_test.cpp
                           LIBS surface_teleop_estimation_testing)
endforeach()

surface_teleop_benchmark(estimator SOURCES bench/estimator_bench.cpp
                         LIBS surface_teleop_estimation_testing)

# The state_estimator node and its ROS glue.
surface_teleop_ros_library(surface_teleop_estimation_ros
  SOURCES src/ros/estimation_state_estimator.cpp
  LIBS surface_teleop_ros surface_teleop_estimation)
surface_teleop_node(state_estimator SOURCES src/nodes/state_estimator_node.cpp
                    LIBS surface_teleop_estimation_ros)
surface_teleop_rostest(state_estimator_node SOURCES test/ros/state_estimator_node.cpp
                       DEPENDS state_estimator m100_sim)
