// Contact sheets of generated sets. With ORG_SIM_PREVIEW_DIR set, also
// renders a preview set there (train split; ORG_SIM_PREVIEW_SCENES (6),
// _FRAMES (12), _WIDTH (640), _HEIGHT (360), _SEED (1)) and its sheet, for
// people to look at.

#include "sim/contact_sheet.h"

#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "sim/dataset_generator.h"
#include "tests/support/test_dir.h"

namespace org::sim {
namespace {

TEST(ContactSheet, OneCellPerShownFrameWithOverlay) {
  testing::TestDir dir;
  SimDatasetOptions o;
  o.out = dir.path();
  o.scenes = 2;
  o.sequences = 1;
  o.frames = 4;
  o.rig.width = 160;
  o.rig.height = 90;
  o.progress.quiet = true;
  GenerateDataset(o);
  ContactSheetOptions c;
  c.thumb_width = 100;
  c.columns = 2;
  c.frames_per_sequence = 2;
  RunContactSheetImpl(dir.path(), dir / "sheet.png", c);
  const cv::Mat sheet = cv::imread((dir / "sheet.png").string());
  ASSERT_FALSE(sheet.empty());
  // 4 cells of (100 + 100) x 56 px in 2 columns, 4 px gaps.
  EXPECT_EQ(sheet.cols, 2 * (200 + 4) + 4);
  EXPECT_EQ(sheet.rows, 2 * (56 + 4) + 4);
  EXPECT_THROW(MakeContactSheet(dir / "nothing", c), Error);
}

TEST(ContactSheet, LabelOverlayTintsFloorAndObstacles) {
  cv::Mat image(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat label(10, 10, CV_8UC1, cv::Scalar(0));
  label(cv::Rect(0, 5, 10, 5)) = 1;
  label(cv::Rect(4, 6, 2, 2)) = 2;
  const cv::Mat out = LabelOverlay(image, label);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(100, 100, 100));
  EXPECT_GT(out.at<cv::Vec3b>(9, 0)[1], 150);  // floor: green
  const cv::Vec3b obstacle = out.at<cv::Vec3b>(6, 4);
  EXPECT_TRUE(obstacle[2] > 150 || obstacle == cv::Vec3b(0, 255, 255));  // red or its yellow outline
}

TEST(ContactSheet, PreviewSetForPeople) {
  const char* preview = std::getenv("ORG_SIM_PREVIEW_DIR");
  if (preview == nullptr) GTEST_SKIP() << "set ORG_SIM_PREVIEW_DIR to render a preview set";
  SimDatasetOptions o;
  o.out = std::filesystem::path(preview) / "root";
  auto env = [](const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : fallback;
  };
  o.scenes = env("ORG_SIM_PREVIEW_SCENES", 6);
  o.sequences = 1;
  o.frames = env("ORG_SIM_PREVIEW_FRAMES", 12);
  o.rig.width = env("ORG_SIM_PREVIEW_WIDTH", 640);
  o.rig.height = env("ORG_SIM_PREVIEW_HEIGHT", 360);
  o.seed = static_cast<uint64_t>(env("ORG_SIM_PREVIEW_SEED", 1));
  const SimDatasetSummary s = GenerateDataset(o);
  std::printf("preview: %d frames in %.1f s (%.2f frames/s)\n", s.frames, s.seconds, s.frames / s.seconds);
  ContactSheetOptions c;
  c.thumb_width = 480;
  RunContactSheetImpl(o.out, std::filesystem::path(preview) / "sheet.png", c);
}

}  // namespace
}  // namespace org::sim
