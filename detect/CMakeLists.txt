# org_detect: the appearance-geometry obstacle detector (one file per stage) and its training.
org_add_library(org_detect PUBLIC_LIBS org_dataset org_core opencv_video opencv_ximgproc opencv_features2d opencv_calib3d TBB::tbb)
# zlib: structured_edge_forest.cc writes gzip-compressed models (.yml.gz).
find_package(ZLIB REQUIRED)
target_link_libraries(org_detect PRIVATE ZLIB::ZLIB)
