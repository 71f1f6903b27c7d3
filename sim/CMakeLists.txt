# org_sim: the reflective-floor renderer and calibration recordings with known answers.
org_add_library(org_sim PUBLIC_LIBS org_dataset org_core TBB::tbb PRIVATE_LIBS apriltag::apriltag opencv_calib3d)
