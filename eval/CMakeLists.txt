# org_eval: measuring the detector the paper's way (metrics, eval runner, report, ROC plot,
# miss diagnosis, input perturbations) and the feature-homography baseline it is compared with.
org_add_library(org_eval PUBLIC_LIBS org_detect org_dataset org_core opencv_features2d opencv_calib3d TBB::tbb)
