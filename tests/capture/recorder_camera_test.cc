// Camera sources: spec parsing, the synthetic camera's time stamps and
// sequence gaps, and a folder played as a camera.

#include "capture/camera_source.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/folder_camera.h"
#include "capture/kobuki_simulator.h"
#include "capture/sim_camera.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

TEST(OpenCamera, ParsesSpecs) {
  CameraOptions o;
  auto sim = OpenCamera("sim:320x200@25", o);
  EXPECT_EQ(sim->info().kind, "sim");
  EXPECT_EQ(sim->info().width, 320);
  EXPECT_EQ(sim->info().height, 200);
  EXPECT_EQ(sim->info().fps, 25);
  EXPECT_THROW(OpenCamera("sim:320by200", o), UsageError);
  EXPECT_THROW(OpenCamera("webcam", o), UsageError);
  EXPECT_THROW(OpenCamera("/dev/video-does-not-exist", o), Error);
}

TEST(SimCamera, ScheduledStampsAndDroppedSequenceNumbers) {
  SimCameraOptions o;
  o.width = 64;
  o.height = 48;
  o.fps = 50;
  o.drop_every = 3;
  o.max_frames = 9;
  SimCamera cam(o);
  cam.Start();
  std::vector<CameraFrame> frames;
  CameraFrame f;
  while (cam.Grab(&f, 1.0)) frames.push_back(f);
  EXPECT_TRUE(cam.finished());
  ASSERT_EQ(frames.size(), 6u);  // 2, 5, 8 were "lost by the device"
  EXPECT_EQ(frames[2].sequence, 3u);
  EXPECT_NEAR(frames[2].time - frames[0].time, 3 / 50.0, 1e-9);
  EXPECT_LE(frames.back().time, MonotonicSeconds());
  EXPECT_EQ(frames[0].bgr.size(), cv::Size(64, 48));
  EXPECT_GT(cv::norm(frames[0].bgr, frames[1].bgr), 0);  // frames differ
}

TEST(FolderCamera, PlaysImagesInNameOrder) {
  testing::TestDir dir;
  for (int i : {2, 0, 1}) {
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), cv::Mat(10, 12, CV_8UC3, cv::Scalar(i, i, i)));
  }
  FolderCameraOptions o;
  o.folder = dir.path();
  o.fps = 100;
  FolderCamera cam(o);
  cam.Start();
  CameraFrame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(cam.Grab(&f, 1.0));
    EXPECT_EQ(f.bgr.at<cv::Vec3b>(0, 0)[0], i);
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
  }
  EXPECT_FALSE(cam.Grab(&f, 0.1));
  EXPECT_TRUE(cam.finished());
  FolderCameraOptions empty;
  empty.folder = dir / "none";
  EXPECT_THROW(FolderCamera{empty}, Error);
}

}  // namespace
}  // namespace org
