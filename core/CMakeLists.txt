# org_core: errors, logging, progress, atomic files, geometry (rigid transforms,
# camera models, ground homography) and the calibration bundle format.
org_add_library(org_core
  PUBLIC_LIBS Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
