// Camera sources: spec parsing, the synthetic camera's time stamps and
// sequence gaps, a folder played as a camera, and the V4L2 camera's
// decisions from driver answers (format negotiation, frame times, frame
// rate). Streaming from a real /dev/video device needs hardware: untested here.

#include "capture/camera_source.h"

#include <linux/videodev2.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/folder_camera.h"
#include "capture/kobuki_simulator.h"
#include "capture/sim_camera.h"
#include "capture/v4l2_camera.h"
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

TEST(V4l2Negotiation, PrefersTheRequestedSizeThenYuyv) {
  const uint32_t yuyv = V4L2_PIX_FMT_YUYV, mjpg = V4L2_PIX_FMT_MJPEG;
  // Both give 1080p: YUYV (first, lossless) wins.
  EXPECT_EQ(PickV4l2Format({{yuyv, yuyv, 1920, 1080}, {mjpg, mjpg, 1920, 1080}}, 1920, 1080), 0);
  // USB 2 webcams: YUYV only up to 1280x720 at speed, MJPEG at 1080p.
  EXPECT_EQ(PickV4l2Format({{yuyv, yuyv, 1280, 720}, {mjpg, mjpg, 1920, 1080}}, 1920, 1080), 1);
  // Neither has the size: the last accepted (the caller warns about the size).
  EXPECT_EQ(PickV4l2Format({{yuyv, yuyv, 640, 480}, {mjpg, mjpg, 1280, 720}}, 1920, 1080), 1);
  // A format the driver substituted (asked MJPEG, got YUYV) or refused is never taken.
  EXPECT_EQ(PickV4l2Format({{0, yuyv, 0, 0}, {yuyv, mjpg, 1920, 1080}}, 1920, 1080), -1);
  EXPECT_EQ(PickV4l2Format({{0, yuyv, 0, 0}, {mjpg, mjpg, 800, 600}}, 1920, 1080), 1);
  EXPECT_EQ(PickV4l2Format({}, 1920, 1080), -1);
}

TEST(V4l2Negotiation, FrameTimesFromDriverStampsOrArrival) {
  std::string source;
  const uint32_t mono_soe = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  const uint32_t mono_eof = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
  EXPECT_DOUBLE_EQ(V4l2FrameTime(1234, 567890, mono_soe, 2000.0, &source), 1234.56789);
  EXPECT_EQ(source, "driver monotonic, start of exposure");
  EXPECT_DOUBLE_EQ(V4l2FrameTime(1234, 5, mono_eof, 2000.0, &source), 1234.000005);
  EXPECT_EQ(source, "driver monotonic, end of frame");
  // Unknown or copied stamps are not on our clock: the arrival time is used.
  EXPECT_EQ(V4l2FrameTime(1234, 5, V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN, 2000.5, &source), 2000.5);
  EXPECT_EQ(source, "arrival (driver stamps not monotonic)");
  EXPECT_EQ(V4l2FrameTime(1234, 5, V4L2_BUF_FLAG_TIMESTAMP_COPY, 2000.5), 2000.5);
  // A monotonic driver that left the stamp empty.
  EXPECT_EQ(V4l2FrameTime(0, 0, mono_soe, 2000.25, &source), 2000.25);
  EXPECT_EQ(source, "arrival (driver left the stamp empty)");
}

TEST(V4l2Negotiation, FrameRateFromTimePerFrame) {
  EXPECT_DOUBLE_EQ(FpsFromTimePerFrame(1, 30, 10.0), 30.0);
  EXPECT_DOUBLE_EQ(FpsFromTimePerFrame(1000, 10000, 5.0), 10.0);
  EXPECT_NEAR(FpsFromTimePerFrame(1001, 30000, 5.0), 29.97, 1e-3);
  EXPECT_EQ(FpsFromTimePerFrame(0, 30, 7.5), 7.5);
  EXPECT_EQ(FpsFromTimePerFrame(1, 0, 7.5), 7.5);
}

}  // namespace
}  // namespace org
