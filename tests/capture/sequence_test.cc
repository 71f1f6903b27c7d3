#include "capture/dataset/sequence.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/dataset/png_info.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const SequenceId kId{"train", "07_Lab", "002"};

cv::Mat TestImage(int i, cv::Size size = cv::Size(16, 12)) {
  cv::Mat m(size, CV_8UC3, cv::Scalar(10 * i, 20, 255 - 10 * i));
  m.at<cv::Vec3b>(3, 4) = cv::Vec3b(1, 2, 3);
  return m;
}

OdometryRecord TestOdometry(int i) {
  OdometryRecord r;
  r.time = 100.0 + 0.1 * i + 1.0 / 3.0;
  r.odom_from_base = PlanarPose(0.1 * i + 1e-17, 0.05 * i, 0.01 * i + 0.1);
  r.linear_velocity = Eigen::Vector3d(0.3, 0.0, 0.0);
  r.angular_velocity = Eigen::Vector3d(0.0, 0.0, 0.1 / 3.0);
  return r;
}

// Writes a sequence of n frames; frames in `labelled` get a label.
void WriteSequence(const fs::path& root, const SequenceId& id, int n, const std::vector<int>& labelled) {
  SequenceWriter writer(root, id);
  for (int i = 1; i <= n; ++i) {
    cv::Mat label;
    if (std::find(labelled.begin(), labelled.end(), i) != labelled.end()) {
      label = cv::Mat(12, 16, CV_8UC1, cv::Scalar(kLabelFloor));
      label(cv::Rect(2, 2, 3, 3)).setTo(kLabelFirstObstacle);
    }
    TimestampRecord ts;
    ts.image_time = 100.0 + 0.1 * i + 0.01;
    ts.odometry_time = TestOdometry(i).time;
    writer.AddFrame(TestImage(i), TestOdometry(i), ts, label);
  }
  writer.Finish();
}

// Replaces line `line_number` (1-based, counting every line) of a text file.
void ReplaceLine(const fs::path& path, int line_number, const std::string& text) {
  std::istringstream in(ReadTextFile(path));
  std::string out, line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    out += (n == line_number ? text : line) + "\n";
  }
  WriteFileAtomic(path, out);
}

std::string LineOf(const fs::path& path, int line_number) {
  std::istringstream in(ReadTextFile(path));
  std::string line;
  for (int n = 0; n < line_number; ++n) std::getline(in, line);
  return line;
}

using org::testing::ErrorOf;

TEST(FrameName, FormatsAndParses) {
  EXPECT_EQ(FrameName("19_Hall", "001", 42), "19_Hall_001_0000042");
  EXPECT_EQ(ParseFrameName("19_Hall_001_0000042", "19_Hall", "001"), 42);
  EXPECT_FALSE(ParseFrameName("19_Hall_001_000004x", "19_Hall", "001"));
  EXPECT_FALSE(ParseFrameName("19_Hall_002_0000042", "19_Hall", "001"));
  EXPECT_FALSE(ParseFrameName("19_Hall_001_0000000", "19_Hall", "001"));
}

TEST(SequencePaths, FollowTheOrgLayout) {
  const SequencePaths p{"/d", {"test", "S", "003"}};
  EXPECT_EQ(p.ImagePath(7), fs::path("/d/image/test/S/003/S_003_0000007_image.png"));
  EXPECT_EQ(p.LabelPath(7), fs::path("/d/gtCoarse_Segmentation/test/S/S_003_0000007_gtCoarse_labelIds.png"));
  EXPECT_EQ(p.OdometryPath(), fs::path("/d/odometry/test/S/S_003_odom.txt"));
  EXPECT_EQ(p.TimestampPath(), fs::path("/d/timestamp/test/S/S_003_ts.txt"));
}

TEST(OdometryFile, RoundTripIsBitExact) {
  testing::TestDir dir;
  std::vector<OdometryRecord> records;
  for (int i = 1; i <= 5; ++i) {
    OdometryRecord r = TestOdometry(i);
    r.frame_name = FrameName("S", "001", i);
    records.push_back(r);
  }
  WriteOdometryFile(dir / "odom.txt", records);
  const std::vector<OdometryRecord> back = ReadOdometryFile(dir / "odom.txt");
  ASSERT_EQ(back.size(), records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(back[i].frame_name, records[i].frame_name);
    EXPECT_EQ(back[i].time, records[i].time);
    EXPECT_EQ(back[i].odom_from_base.translation, records[i].odom_from_base.translation);
    EXPECT_EQ(back[i].odom_from_base.rotation.coeffs(), records[i].odom_from_base.rotation.coeffs());
    EXPECT_EQ(back[i].linear_velocity, records[i].linear_velocity);
    EXPECT_EQ(back[i].angular_velocity, records[i].angular_velocity);
  }
}

TEST(OdometryFile, ReadsOrgColumnsCommentsAndBlankLines) {
  testing::TestDir dir;
  // name t x y z qx qy qz qw vx vy vz wx wy wz
  WriteFileAtomic(dir / "o.txt",
                  "# comment\n\nS_001_0000001 1.5 2 3 0 0 0 0.7071067811865476 0.7071067811865476 0.1 0 0 0 0 0.2\n");
  const auto r = ReadOdometryFile(dir / "o.txt");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].time, 1.5);
  EXPECT_EQ(r[0].odom_from_base.translation, Eigen::Vector3d(2, 3, 0));
  EXPECT_NEAR(YawOf(r[0].odom_from_base.rotation), M_PI / 2, 1e-12);
  EXPECT_EQ(r[0].linear_velocity.x(), 0.1);
  EXPECT_EQ(r[0].angular_velocity.z(), 0.2);
}

struct BadOdometryCase {
  std::string row;
  std::string expected;
};

TEST(OdometryFile, EachBadRowGivesItsOwnErrorWithFileAndLine) {
  testing::TestDir dir;
  const std::string good = "S_001_0000001 1 0 0 0 0 0 0 1 0 0 0 0 0 0";
  const std::vector<BadOdometryCase> cases = {
      {"S_001_0000002 2 0 0 0 0 0 0 1 0 0 0 0 0", "expected 15 columns"},
      {"S_001_0000002 2 0 0 abc 0 0 0 1 0 0 0 0 0 0", "column 5 (z): expected a finite number, got 'abc'"},
      {"S_001_0000002 nan 0 0 0 0 0 0 1 0 0 0 0 0 0", "column 2 (t): expected a finite number, got 'nan'"},
      {"S_001_0000002 2 0 0 0 0 0 0 1.01 0 0 0 0 0 0", "expected a unit quaternion"},
      {"S_001_0000002 0.5 0 0 0 0 0 0 1 0 0 0 0 0 0", "time stamp goes backwards"},
  };
  for (const auto& c : cases) {
    const fs::path path = dir / "odom.txt";
    WriteFileAtomic(path, "# header\n" + good + "\n" + c.row + "\n");
    const std::string error = ErrorOf([&] { ReadOdometryFile(path); });
    EXPECT_THAT(error, HasSubstr(path.string() + ":3: ")) << c.row;
    EXPECT_THAT(error, HasSubstr(c.expected)) << c.row;
    std::vector<std::string> problems;
    EXPECT_EQ(ReadOdometryFile(path, &problems).size(), 1u);
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_EQ(problems[0], error);
  }
}

TEST(OdometryFile, CollectingReaderReportsEveryProblem) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "o.txt",
                  "S_001_0000001 1 0 0 0 0 0 0 1 0 0 0 0 0 0\n"
                  "S_001_0000002 x 0 0 0 0 0 0 1 0 0 0 0 0 0\n"
                  "S_001_0000003 3 0 0 0 0 0 0 2 0 0 0 0 0 0\n"
                  "S_001_0000004 4 0 0 0 0 0\n");
  std::vector<std::string> problems;
  EXPECT_EQ(ReadOdometryFile(dir / "o.txt", &problems).size(), 1u);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_THAT(problems[0], HasSubstr(":2: "));
  EXPECT_THAT(problems[1], HasSubstr(":3: "));
  EXPECT_THAT(problems[2], HasSubstr(":4: "));
}

TEST(TimestampFile, RoundTripAndErrors) {
  testing::TestDir dir;
  std::vector<TimestampRecord> records = {{"S_001_0000001", 1.0 / 3.0, 0.3}, {"S_001_0000002", 0.5, 0.49}};
  WriteTimestampFile(dir / "ts.txt", records);
  const auto back = ReadTimestampFile(dir / "ts.txt");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].frame_name, "S_001_0000001");
  EXPECT_EQ(back[0].image_time, 1.0 / 3.0);
  EXPECT_EQ(back[1].odometry_time, 0.49);

  WriteFileAtomic(dir / "bad.txt", "S_001_0000001 1 1\nS_001_0000002 0.5 1\n");
  EXPECT_THAT(ErrorOf([&] { ReadTimestampFile(dir / "bad.txt"); }),
              HasSubstr("bad.txt:2: image time stamp goes backwards"));
  WriteFileAtomic(dir / "bad.txt", "S_001_0000001 1\n");
  EXPECT_THAT(ErrorOf([&] { ReadTimestampFile(dir / "bad.txt"); }), HasSubstr("bad.txt:1: expected 3 columns"));
  WriteFileAtomic(dir / "bad.txt", "S_001_0000001 1 inf\n");
  EXPECT_THAT(ErrorOf([&] { ReadTimestampFile(dir / "bad.txt"); }),
              HasSubstr("bad.txt:1: column 3 (odometry_time): expected a finite number"));
}

TEST(Sequence, WrittenSequenceReadsBack) {
  testing::TestDir dir;
  WriteSequence(dir.path(), kId, 7, {2, 5});
  const Sequence seq = Sequence::Open(dir.path(), kId);
  ASSERT_EQ(seq.size(), 7u);
  EXPECT_EQ(seq.NumLabelled(), 2u);
  for (size_t i = 0; i < seq.size(); ++i) {
    const Frame& f = seq.frames()[i];
    EXPECT_EQ(f.number, static_cast<int>(i) + 1);
    EXPECT_EQ(f.name, FrameName(kId.scene, kId.seq, f.number));
    EXPECT_EQ(f.odometry.frame_name, f.name);
    EXPECT_EQ(f.odometry.time, TestOdometry(f.number).time);
    EXPECT_EQ(f.odometry.odom_from_base.translation, TestOdometry(f.number).odom_from_base.translation);
    ASSERT_TRUE(f.timestamp.has_value());
    EXPECT_EQ(f.timestamp->image_time, 100.0 + 0.1 * f.number + 0.01);
    const cv::Mat image = seq.ReadImage(i);
    EXPECT_EQ(cv::norm(image, TestImage(f.number), cv::NORM_INF), 0.0);
    EXPECT_EQ(seq.ReadLabel(i).has_value(), f.number == 2 || f.number == 5);
  }
  const cv::Mat label = *seq.ReadLabel(1);
  EXPECT_EQ(label.type(), CV_8UC1);
  EXPECT_EQ(label.at<uint8_t>(3, 3), kLabelFirstObstacle);
  EXPECT_EQ(label.at<uint8_t>(10, 10), kLabelFloor);
  const double step = std::hypot(0.1, 0.05);
  EXPECT_NEAR(seq.TravelledDistance(), 6 * step, 1e-12);
  EXPECT_NEAR(seq.Duration(), 0.6, 1e-12);
}

TEST(Sequence, DatasetEnumeratesAndResolvesPaths) {
  testing::TestDir dir;
  WriteSequence(dir.path(), kId, 2, {});
  WriteSequence(dir.path(), {"test", "01_Hall", "001"}, 2, {});
  WriteSequence(dir.path(), {"train", "07_Lab", "001"}, 2, {});
  const Dataset d = Dataset::Open(dir.path());
  ASSERT_EQ(d.Sequences().size(), 3u);
  EXPECT_EQ(d.Sequences()[0], (SequenceId{"test", "01_Hall", "001"}));
  EXPECT_EQ(d.Sequences()[1], (SequenceId{"train", "07_Lab", "001"}));
  EXPECT_EQ(d.Sequences("train").size(), 2u);

  const DatasetSelection all = ResolveDatasetPath(dir.path() / "", "test");
  EXPECT_EQ(all.root, dir.path());
  ASSERT_EQ(all.sequences.size(), 1u);
  const DatasetSelection one = ResolveDatasetPath(dir.path() / "image/train/07_Lab/002");
  EXPECT_EQ(fs::weakly_canonical(one.root), fs::weakly_canonical(dir.path()));
  ASSERT_EQ(one.sequences.size(), 1u);
  EXPECT_EQ(one.sequences[0], kId);
  EXPECT_THAT(ErrorOf([&] { ResolveDatasetPath(dir / "nope"); }), HasSubstr("no such file or folder"));
  EXPECT_THAT(ErrorOf([&] { ResolveDatasetPath(dir / "odometry"); }), HasSubstr("not a dataset root"));
}

TEST(Sequence, WriterFlushesTextFilesEvery50Frames) {
  testing::TestDir dir;
  {
    SequenceWriter writer(dir.path(), kId);
    for (int i = 1; i <= 51; ++i) writer.AddFrame(TestImage(i, cv::Size(4, 4)), TestOdometry(i), {"", 0.1 * i, 0.1 * i});
    // Not finished: the file holds the first 50 frames.
    EXPECT_EQ(ReadOdometryFile(writer.paths().OdometryPath()).size(), 50u);
    EXPECT_EQ(ReadTimestampFile(writer.paths().TimestampPath()).size(), 50u);
  }  // the destructor writes the rest
  EXPECT_EQ(ReadOdometryFile(SequencePaths{dir.path(), kId}.OdometryPath()).size(), 51u);
}

TEST(Sequence, WriterRefusesToOverwriteAndBadFrames) {
  testing::TestDir dir;
  WriteSequence(dir.path(), kId, 1, {});
  EXPECT_THAT(ErrorOf([&] { SequenceWriter(dir.path(), kId); }), HasSubstr("already exists"));
  SequenceWriter w(dir.path(), {"train", "07_Lab", "003"});
  OdometryRecord bad = TestOdometry(1);
  bad.time = std::nan("");
  EXPECT_THAT(ErrorOf([&] { w.AddFrame(TestImage(1), bad, {}); }), HasSubstr("finite"));
  w.AddFrame(TestImage(1), TestOdometry(2), {});
  EXPECT_THAT(ErrorOf([&] { w.AddFrame(TestImage(2), TestOdometry(1), {}); }), HasSubstr("backwards"));
  EXPECT_THAT(ErrorOf([&] { w.AddFrame(TestImage(2, cv::Size(8, 8)), TestOdometry(3), {}); }), HasSubstr("earlier frames"));
  EXPECT_THAT(ErrorOf([&] { w.AddFrame(TestImage(2), TestOdometry(3), {}, cv::Mat(12, 16, CV_8UC3)); }),
              HasSubstr("label"));
  EXPECT_EQ(w.num_frames(), 1);
}

class DamagedSequence : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteSequence(dir_.path(), kId, 4, {3});
    paths_ = SequencePaths{dir_.path(), kId};
  }
  std::string OpenError() const {
    return ErrorOf([&] { Sequence::Open(dir_.path(), kId); });
  }
  testing::TestDir dir_;
  SequencePaths paths_;
};

TEST_F(DamagedSequence, MissingImage) {
  fs::remove(paths_.ImagePath(2));
  const std::string e = OpenError();
  EXPECT_THAT(e, HasSubstr(paths_.OdometryPath().string() + ":3: "));  // header + row 2
  EXPECT_THAT(e, HasSubstr("07_Lab_002_0000002_image.png is missing"));
}

TEST_F(DamagedSequence, ExtraOdometryRow) {
  fs::remove(paths_.ImagePath(4));
  EXPECT_THAT(OpenError(), HasSubstr("4 odometry rows for 3 images"));
}

TEST_F(DamagedSequence, RowsOutOfOrder) {
  const std::string row2 = LineOf(paths_.OdometryPath(), 3);
  const std::string row3 = LineOf(paths_.OdometryPath(), 4);
  ReplaceLine(paths_.OdometryPath(), 3, row3);
  ReplaceLine(paths_.OdometryPath(), 4, row2);
  // Times now go backwards at line 4.
  EXPECT_THAT(OpenError(), HasSubstr(":4: time stamp goes backwards"));
}

TEST_F(DamagedSequence, WrongNameInRow) {
  std::string row = LineOf(paths_.OdometryPath(), 2);
  row.replace(0, row.find(' '), "07_Lab_002_0000009");
  ReplaceLine(paths_.OdometryPath(), 2, row);
  EXPECT_THAT(OpenError(), HasSubstr(":2: "));
}

TEST_F(DamagedSequence, TimestampCountMismatch) {
  ReplaceLine(paths_.TimestampPath(), 5, "# gone");
  EXPECT_THAT(OpenError(), HasSubstr("3 time stamp rows for 4 images"));
}

TEST_F(DamagedSequence, LabelWithoutImage) {
  fs::remove(paths_.ImagePath(4));
  fs::copy_file(paths_.LabelPath(3), paths_.LabelPath(4));
  EXPECT_THAT(OpenError(), HasSubstr("which has no image"));
}

TEST_F(DamagedSequence, LabelOfWrongSizeOrChannels) {
  const Sequence ok = Sequence::Open(dir_.path(), kId);
  WriteImageAtomic(paths_.LabelPath(3), cv::Mat(6, 8, CV_8UC1, cv::Scalar(1)));
  const Sequence seq = Sequence::Open(dir_.path(), kId);
  EXPECT_THAT(ErrorOf([&] { seq.ReadLabel(2); }), HasSubstr("label is 8x6 but its image is 16x12"));
  WriteImageAtomic(paths_.LabelPath(3), cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 1, 1)));
  EXPECT_THAT(ErrorOf([&] { seq.ReadLabel(2); }), HasSubstr("expected an 8-bit single-channel label PNG, got 3"));
  EXPECT_THAT(ErrorOf([&] { seq.ReadLabel(2); }), HasSubstr(paths_.LabelPath(3).string()));
}

TEST(PngInfo, ReadsHeader) {
  testing::TestDir dir;
  WriteImageAtomic(dir / "a.png", cv::Mat(7, 9, CV_8UC3, cv::Scalar(0)));
  WriteImageAtomic(dir / "b.png", cv::Mat(5, 3, CV_8UC1, cv::Scalar(0)));
  const auto a = ReadPngInfo(dir / "a.png");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->width, 9);
  EXPECT_EQ(a->height, 7);
  EXPECT_EQ(a->channels, 3);
  const auto b = ReadPngInfo(dir / "b.png");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->channels, 1);
  EXPECT_EQ(b->bit_depth, 8);
  WriteFileAtomic(dir / "c.png", "not a png at all, really not");
  std::string why;
  EXPECT_FALSE(ReadPngInfo(dir / "c.png", &why));
  EXPECT_THAT(why, HasSubstr("not a PNG"));
}

}  // namespace
}  // namespace org
