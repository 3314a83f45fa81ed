cmake_minimum_required(VERSION 3.16)
project(surface_teleop)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs visualization_msgs stereo_msgs
  diagnostic_msgs tf2 tf2_ros tf2_eigen tf2_geometry_msgs message_generation)
find_package(Eigen3 REQUIRED)

add_message_files(FILES TeleopCommand.msg ControllerStatus.msg VoStatus.msg EstimatorStatus.msg
                  SurfaceCandidate.msg)
add_service_files(FILES SetSurface.srv SDKControlAuthority.srv DroneTaskControl.srv
                  DroneArmControl.srv AcceptCandidate.srv AuthenticatedAction.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS roscpp std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs visualization_msgs
                 stereo_msgs diagnostic_msgs tf2 tf2_ros message_runtime)

# --- helpers shared by the area fragments in cmake/ ---------------------------------------

# Core library of one area: plain C++ with Eigen (and whatever the area adds), never roscpp:
# catkin's include directories are deliberately not visible to it.
function(surface_teleop_core_library area)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;INCLUDES" ${ARGN})
  set(target surface_teleop_${area})
  add_library(${target} ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include ${ARG_INCLUDES})
  target_link_libraries(${target} PUBLIC Eigen3::Eigen ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# ROS glue shared by the nodes (src/ros/), linked by every node.
function(surface_teleop_ros_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include ${catkin_INCLUDE_DIRS})
  target_link_libraries(${name} PUBLIC ${catkin_LIBRARIES} ${ARG_LIBS})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
endfunction()

# A thin node: src/nodes/<name>_node.cpp.
function(surface_teleop_node name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include ${catkin_INCLUDE_DIRS})
  target_link_libraries(${name} ${catkin_LIBRARIES} ${ARG_LIBS})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()

# A gtest on a core library, no roscore: test/unit/<area>_<thing>_test.cpp. gtest's main is
# linked in unless the test has its own (OWN_MAIN).
function(surface_teleop_unit_test name)
  cmake_parse_arguments(ARG "OWN_MAIN" "" "SOURCES;LIBS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    catkin_add_gtest(${name} ${ARG_SOURCES})
    target_link_libraries(${name} ${ARG_LIBS})
    if(NOT ARG_OWN_MAIN)
      target_link_libraries(${name} gtest_main)
    endif()
  endif()
endfunction()

# A rostest whose checker is a gtest node: test/ros/<name>.test + test/ros/<name>.cpp.
function(surface_teleop_rostest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;DEPENDS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    add_rostest_gtest(${name} test/ros/${name}.test ${ARG_SOURCES})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include
                                               ${catkin_INCLUDE_DIRS})
    target_link_libraries(${name} ${catkin_LIBRARIES} ${ARG_LIBS})
    add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${ARG_DEPENDS})
  endif()
endfunction()

# A rostest whose checker is a script or another node (no gtest executable of its own).
# ARGS (name:=value) registers one more variant of the same launch file.
function(surface_teleop_rostest_script name)
  cmake_parse_arguments(ARG "" "" "DEPENDS;ARGS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    add_rostest(test/ros/${name}.test DEPENDENCIES ${ARG_DEPENDS} ARGS ${ARG_ARGS})
  endif()
endfunction()

# A benchmark: bench/<name>_bench.cpp -> bench_<name>, built by `make benchmarks` (not by
# default), run by `scripts/run bench <name>`.
find_package(benchmark REQUIRED)
add_custom_target(benchmarks)
function(surface_teleop_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(bench_${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  target_link_libraries(bench_${name} ${ARG_LIBS})
  set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  add_dependencies(benchmarks bench_${name})
endfunction()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()

# --- areas: one fragment each ----------------------------------------------------------------
# SURFACE_TELEOP_AREAS limits the build to some fragments (e.g. "control;ros_glue") while
# working on one area; empty builds them all.
set(SURFACE_TELEOP_AREAS "" CACHE STRING "cmake/<area>.cmake fragments to build (empty: all)")
file(GLOB SURFACE_TELEOP_AREA_FRAGMENTS ${PROJECT_SOURCE_DIR}/cmake/*.cmake)
list(SORT SURFACE_TELEOP_AREA_FRAGMENTS)
foreach(fragment ${SURFACE_TELEOP_AREA_FRAGMENTS})
  get_filename_component(area ${fragment} NAME_WE)
  if(NOT SURFACE_TELEOP_AREAS OR area IN_LIST SURFACE_TELEOP_AREAS)
    include(${fragment})
  endif()
endforeach()

install(DIRECTORY launch config urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
