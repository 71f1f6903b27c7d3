// The frame writer (bounded queue, PNG pool, ordered commit) and sequence numbering.

#include "capture/frame_writer.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "capture/sequence_recorder.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

FrameJob Job(int i, int width = 64, int height = 48) {
  FrameJob job;
  job.bgr = cv::Mat(height, width, CV_8UC3, cv::Scalar(i % 256, 10, 200));
  job.image_time = 1000.0 + 0.1 * i;
  job.odometry_time = job.image_time;
  job.pose.x = 0.01 * i;
  job.pose.y = -0.002 * i;
  job.pose.yaw = 0.05 * i;
  job.pose.v = 0.1;
  return job;
}

TEST(FrameWriter, WritesReadableSequenceInOrder) {
  testing::TestDir dir;
  const SequencePaths paths{dir.path(), {"train", "scene_a", "001"}};
  FrameWriterOptions o;
  o.threads = 3;
  o.queue_capacity = 100;
  o.fsync_images = false;
  FrameWriter writer(paths, o);
  for (int i = 0; i < 25; ++i) ASSERT_TRUE(writer.TryPush(Job(i)));
  writer.Finish();
  EXPECT_EQ(writer.counters().written, 25u);
  const Sequence seq = Sequence::Open(dir.path(), paths.id);
  ASSERT_EQ(seq.size(), 25u);
  for (int i = 0; i < 25; ++i) {
    const Frame& f = seq.frames()[static_cast<size_t>(i)];
    EXPECT_EQ(f.name, FrameName("scene_a", "001", i + 1));
    EXPECT_NEAR(f.odometry.time, 1000.0 + 0.1 * i, 1e-9);
    EXPECT_NEAR(f.odometry.odom_from_base.translation.x(), 0.01 * i, 1e-12);
    EXPECT_NEAR(YawOf(f.odometry.odom_from_base.rotation), std::remainder(0.05 * i, 2 * M_PI), 1e-9);
    ASSERT_TRUE(f.timestamp);
  }
  EXPECT_EQ(seq.ReadImage(7).at<cv::Vec3b>(3, 3)[0], 7);  // frame 8 holds job 7: order kept
  EXPECT_FALSE(std::filesystem::exists(writer.pending_dir()));
}

TEST(FrameWriter, FullQueueDropsAndCountsNeverBlocks) {
  testing::TestDir dir;
  const SequencePaths paths{dir.path(), {"test", "scene_b", "002"}};
  FrameWriterOptions o;
  o.threads = 1;
  o.queue_capacity = 2;
  o.png.zlib_level = 9;
  FrameWriter writer(paths, o);
  // The jobs are built before the loop and share one noise image, so that a
  // push costs a reference count while an encode of 1280x960 noise at zlib 9
  // costs tens of ms: one encoder and two queue slots cannot keep up with 40
  // pushes on any machine, however fast (a uniform 640x480 image built in the
  // loop could: CI once accepted all 40).
  cv::Mat noise(960, 1280, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(256));
  std::vector<FrameJob> jobs;
  for (int i = 0; i < 40; ++i) {
    jobs.push_back(Job(i, 1, 1));
    jobs.back().bgr = noise;
  }
  int accepted = 0;
  for (FrameJob& job : jobs) accepted += writer.TryPush(std::move(job));
  writer.Finish();
  EXPECT_GE(accepted, o.queue_capacity);
  const FrameWriterCounters c = writer.counters();
  EXPECT_LT(accepted, 40);
  EXPECT_EQ(c.pushed, static_cast<uint64_t>(accepted));
  EXPECT_EQ(c.dropped_queue_full, static_cast<uint64_t>(40 - accepted));
  EXPECT_EQ(c.written, c.pushed);
  EXPECT_EQ(Sequence::Open(dir.path(), paths.id).size(), static_cast<size_t>(accepted));
}

TEST(SequenceRecorder, NextSequenceNumber) {
  testing::TestDir dir;
  EXPECT_EQ(NextSequenceNumber(dir.path(), "train", "hall"), "001");
  std::filesystem::create_directories(dir.path() / "image/train/hall/001");
  std::filesystem::create_directories(dir.path() / "image/train/hall/004");
  std::filesystem::create_directories(dir.path() / "image/test/hall/009");
  EXPECT_EQ(NextSequenceNumber(dir.path(), "train", "hall"), "005");
  std::filesystem::create_directories(dir.path() / "odometry/train/hall");
  std::FILE* f = std::fopen((dir.path() / "odometry/train/hall/hall_007_odom.txt").c_str(), "w");
  std::fclose(f);
  EXPECT_EQ(NextSequenceNumber(dir.path(), "train", "hall"), "008");
}

TEST(RecorderOptions, CheckNamesTheProblem) {
  RecorderOptions o;
  o.root = "/tmp/x";
  o.scene = "a scene";
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("scene"), std::string::npos);
  o.scene = "hall";
  o.split = "val";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("split"), std::string::npos);
  o.split = "train";
  EXPECT_TRUE(o.Check(&why)) << why;
}

}  // namespace
}  // namespace org
