# `org import rosbag`: ROS 1 bags -> ORG sequences. Two targets:
# org_rosbag_io (capture/rosbag/io/): the only code that includes ROS headers,
#   reading bags through Debian's ROS 1 libraries (librosbag-storage-dev,
#   libsensor-msgs-dev, libnav-msgs-dev, libtf2-msgs-dev, libcv-bridge-dev).
#   Compiled as C++17: ROS 1's generated message headers use
#   std::allocator<void>::rebind, which C++20 removed. Its headers are ROS-free.
# org_rosbag (capture/rosbag/*.cc): the importer (topic choice, odometry
#   track, interpolation with the recorder's PoseInterpolator, writing).
# Linked like the rest: found by cmake/OrgRosbag.cmake (the Debian packages
# ship pkg-config files whose Requires: name a missing pluginlib.pc, so the
# libraries are found one by one).
include(${PROJECT_SOURCE_DIR}/cmake/OrgRosbag.cmake)

file(GLOB rosbag_io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cc)
add_library(org_rosbag_io STATIC ${rosbag_io_sources})
set_target_properties(org_rosbag_io PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(org_rosbag_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(org_rosbag_io PUBLIC org_core PRIVATE org::ros1_bag)

file(GLOB rosbag_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(org_rosbag STATIC ${rosbag_sources})
target_include_directories(org_rosbag PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(org_rosbag PUBLIC org_capture org_dataset org_core PRIVATE org_rosbag_io)
