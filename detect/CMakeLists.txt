# org_detect: the appearance-geometry obstacle detector (one file per stage) and its training.
org_add_library(org_detect PUBLIC_LIBS org_dataset org_core opencv_video opencv_ximgproc opencv_features2d opencv_calib3d TBB::tbb)
