# Two targets, split by who may use them:
# org_dataset (capture/dataset/): the ORG dataset layout (formats.md s.2),
#   target.yaml and ground_pairs.yaml: what capture writes and every other
#   tool reads. Depends on org_core only.
# org_capture (capture/*.cc): recording (Kobuki base, cameras,
#   synchronisation, writer). Only apps/ and tests link it.
file(GLOB dataset_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dataset/*.cc)
file(GLOB capture_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)

if(dataset_sources)
  add_library(org_dataset STATIC ${dataset_sources})
  target_include_directories(org_dataset PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(org_dataset PUBLIC org_core)
else()
  add_library(org_dataset INTERFACE)
  target_link_libraries(org_dataset INTERFACE org_core)
endif()

if(capture_sources)
  add_library(org_capture STATIC ${capture_sources})
  target_include_directories(org_capture PUBLIC ${PROJECT_SOURCE_DIR})
  # zlib: capture/png_encoder.cc (fixed-filter PNG for recording).
  find_package(ZLIB REQUIRED)
  target_link_libraries(org_capture PUBLIC org_dataset org_core opencv_videoio PRIVATE PkgConfig::LIBUSB ZLIB::ZLIB)
else()
  add_library(org_capture INTERFACE)
  target_link_libraries(org_capture INTERFACE org_dataset org_core)
endif()
add_subdirectory(rosbag)
