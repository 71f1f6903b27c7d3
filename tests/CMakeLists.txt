# Tests mirror the source folders: tests/<folder>/<concept>_test.cc, one
# binary each, registered with ctest as <folder>/<concept>_test.
add_library(org_test_support STATIC support/test_dir.cc)
target_include_directories(org_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(org_test_support PUBLIC org_core GTest::gtest GTest::gmock)

org_add_tests(core LIBS org_core opencv_calib3d)  # calib3d: camera models checked against cv::projectPoints
org_add_tests(capture LIBS org_dataset org_capture)
# The rosbag importer's tests write their bags with the rosbag API (C++17, as
# capture/rosbag/io/; the header is ROS-free).
add_library(org_rosbag_test_bags STATIC capture/rosbag_test_bags.cc)
set_target_properties(org_rosbag_test_bags PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(org_rosbag_test_bags PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(org_rosbag_test_bags PRIVATE org::ros1_bag)
foreach(test rosbag_import_test rosbag_import_e2e_test)
  if(TARGET capture_${test})
    target_link_libraries(capture_${test} PRIVATE org_rosbag org_rosbag_test_bags)
  endif()
endforeach()
org_add_tests(sim LIBS org_sim)
org_add_tests(detect LIBS org_detect org_sim)
org_add_tests(eval LIBS org_eval org_sim)
org_add_tests(calib LIBS org_calib org_sim)
org_add_tests(annotate LIBS org_annotate org_sim org_calib)  # calib: the ground round trip
org_add_tests(apps LIBS org_core org_dataset org_sim)
