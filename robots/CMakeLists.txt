gnm_room(robots DEPS gnm_core ${OCTOMAP_LIBRARIES} ${OMPL_LIBRARIES} Threads::Threads)
target_include_directories(gnm_robots SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS})

# The ros driver (robots/drivers/ros_robot.cpp) is built when Debian's roscpp, cv_bridge and the
# sensor/nav/geometry message headers are present; without them the library leaves it out and
# a `ros` driver section is refused with a message naming the packages.
option(GNM_WITH_ROS "Build the ros driver when roscpp and cv_bridge are found" ON)
set(GNM_HAVE_ROS OFF)
if(GNM_WITH_ROS)
  pkg_check_modules(GNM_ROS QUIET IMPORTED_TARGET roscpp cv_bridge)
  find_path(GNM_ROS_IMAGE_MSG sensor_msgs/Image.h)
  find_path(GNM_ROS_ODOM_MSG nav_msgs/Odometry.h)
  find_path(GNM_ROS_TWIST_MSG geometry_msgs/Twist.h)
  if(GNM_ROS_FOUND AND GNM_ROS_IMAGE_MSG AND GNM_ROS_ODOM_MSG AND GNM_ROS_TWIST_MSG)
    set(GNM_HAVE_ROS ON)
  endif()
endif()
if(GNM_HAVE_ROS)
  target_link_libraries(gnm_robots PUBLIC PkgConfig::GNM_ROS)
  target_compile_definitions(gnm_robots PUBLIC GNM_HAVE_ROS)
  # ROS 1's generated message headers use std::allocator<void>::rebind, which C++20 removed: the
  # one file that includes them is C++17 (libstdc++ keeps the two ABI-compatible).
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/drivers/ros_robot.cpp
                              PROPERTIES COMPILE_OPTIONS "-std=c++17")
  message(STATUS "gnm: ros driver ON (roscpp ${GNM_ROS_roscpp_VERSION})")
else()
  get_target_property(robot_sources gnm_robots SOURCES)
  list(FILTER robot_sources EXCLUDE REGEX "/drivers/ros_robot\\.cpp$")
  set_property(TARGET gnm_robots PROPERTY SOURCES ${robot_sources})
  message(STATUS "gnm: ros driver OFF (needs libroscpp-dev, libcv-bridge-dev and the message headers)")
endif()
set(GNM_HAVE_ROS ${GNM_HAVE_ROS} PARENT_SCOPE)
