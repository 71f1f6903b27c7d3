# org::ros1_bag: Debian bookworm's ROS 1 bag reader and message headers, as
# one imported target (include dirs + libraries), for capture/rosbag/io/ and
# the tests that write bags.
#
# Why not pkg_check_modules(rosbag_storage cv_bridge): rosbag_storage.pc
# requires pluginlib.pc, which Debian's (ROS 2) pluginlib-dev does not ship,
# and its CMake config pulls in ament (Python); cv_bridge.pc links every
# OpenCV module. rosbag/bag.h includes <pluginlib/class_loader.hpp>, whose
# headers sit one folder deeper (/usr/include/<pkg>/<pkg>/...).
if(TARGET org::ros1_bag)
  return()
endif()

set(_org_ros_missing "")
set(_org_ros_libs "")
foreach(lib rosbag_storage cv_bridge roscpp_serialization rostime cpp_common console_bridge)
  find_library(ORG_ROS_LIB_${lib} ${lib})
  if(ORG_ROS_LIB_${lib})
    list(APPEND _org_ros_libs ${ORG_ROS_LIB_${lib}})
  else()
    list(APPEND _org_ros_missing "lib${lib}")
  endif()
endforeach()

set(_org_ros_includes "")
# header -> path suffix it lives under
foreach(entry "rosbag/bag.h|" "sensor_msgs/Image.h|" "nav_msgs/Odometry.h|" "tf2_msgs/TFMessage.h|"
              "cv_bridge/cv_bridge.h|" "console_bridge/console.h|" "ros/package.h|"
              "pluginlib/class_loader.hpp|pluginlib" "class_loader/class_loader.hpp|class_loader"
              "rcutils/logging_macros.h|rcutils" "rcpputils/shared_library.hpp|rcpputils"
              "ament_index_cpp/get_resource.hpp|ament_index_cpp" "tinyxml2.h|")
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 header)
  string(MAKE_C_IDENTIFIER "${header}" var)
  list(LENGTH parts n)
  set(suffix "")
  if(n GREATER 1)
    list(GET parts 1 suffix)
  endif()
  find_path(ORG_ROS_INC_${var} ${header} PATH_SUFFIXES ${suffix})
  if(ORG_ROS_INC_${var})
    list(APPEND _org_ros_includes ${ORG_ROS_INC_${var}})
  else()
    list(APPEND _org_ros_missing "${header}")
  endif()
endforeach()

if(_org_ros_missing)
  string(REPLACE ";" ", " _org_ros_missing_text "${_org_ros_missing}")
  message(FATAL_ERROR "org import rosbag needs Debian's ROS 1 bag libraries; missing: ${_org_ros_missing_text}.\n"
                      "Run scripts/install-deps (librosbag-storage-dev libsensor-msgs-dev libnav-msgs-dev "
                      "libtf2-msgs-dev libcv-bridge-dev).")
endif()
list(REMOVE_DUPLICATES _org_ros_includes)
add_library(org::ros1_bag INTERFACE IMPORTED GLOBAL)
target_include_directories(org::ros1_bag SYSTEM INTERFACE ${_org_ros_includes})
target_link_libraries(org::ros1_bag INTERFACE ${_org_ros_libs} opencv_core opencv_imgproc opencv_imgcodecs)
