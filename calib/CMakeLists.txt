# org_calib: intrinsics (AprilGrid, checkerboard), odometry-camera extrinsics, ground plane.
org_add_library(org_calib PUBLIC_LIBS org_dataset org_core Ceres::ceres opencv_calib3d opencv_features2d PRIVATE_LIBS apriltag::apriltag opencv_videoio opencv_video)
