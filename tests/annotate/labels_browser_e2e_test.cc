// The labelling page in a real headless Chromium (Debian's chromium, driven
// over WebDriver by chromedriver): draw floor and obstacles, save, and check
// the label PNG's pixel values; undo/redo; vertex editing; fill, eraser and
// copying the previous frame; restoring a kept version; a screenshot of the
// page. The page is opened at the printed URL (with the run's secret).

#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "annotate/annotate_server.h"
#include "core/atomic_file.h"
#include "tests/annotate/annotate_fixture.h"
#include "tests/annotate/webdriver.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;
using testing::WebDriver;

constexpr int kW = 64;
constexpr int kH = 48;

class LabelsPageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    driver_ = new WebDriver();
    start_error_ = new std::string(driver_->Start());
  }
  static void TearDownTestSuite() {
    delete driver_;
    delete start_error_;
  }
  void SetUp() override {
    ASSERT_TRUE(start_error_->empty()) << *start_error_;
    // Frame 1 is labelled all floor; frames 2 and 3 are not.
    testing::WriteTestDataset(root(), 3, kW, kH, {1});
    LabelSessionOptions session;
    session.root = root();
    AnnotateServerOptions options;
    options.port = 0;
    server_ = AnnotateServer::ForLabels(session, options);
    server_->Start();
  }
  void TearDown() override {
    if (server_) server_->Stop();
  }

  fs::path root() const { return dir_.path() / "root"; }
  fs::path LabelPath(int frame) const { return SequencePaths{root(), testing::kTestSequence}.LabelPath(frame); }

  void Open(int index) {
    driver_->Navigate(server_->Url() + "#frame=" + std::to_string(index));
    ASSERT_TRUE(driver_->WaitFor("window.orgLabels && orgLabels.ready && orgLabels.index === " +
                                 std::to_string(index)))
        << "page did not load: " << driver_->Execute("return document.getElementById('status').textContent;");
  }
  // Viewport point of image pixel (u, v).
  std::pair<double, double> At(double u, double v) {
    const auto p = driver_->Execute("return orgLabels.imageToClient(arguments[0], arguments[1]);", {u, v});
    return {p[0].get<double>(), p[1].get<double>()};
  }
  void ClickImage(double u, double v) {
    const auto [x, y] = At(u, v);
    driver_->ClickAt(x, y);
  }
  int Count(int value) { return driver_->Execute("return orgLabels.count(arguments[0]);", {value}).get<int>(); }
  int Pixel(int u, int v) { return driver_->Execute("return orgLabels.pixel(arguments[0], arguments[1]);", {u, v}).get<int>(); }
  void SaveAndWait(int expected_saves) {
    driver_->PressKeys("s");
    ASSERT_TRUE(driver_->WaitFor("!orgLabels.saving && orgLabels.savedCount === " + std::to_string(expected_saves)))
        << driver_->Execute("return orgLabels.error;");
  }
  cv::Mat ReadLabel(int frame) { return cv::imread(LabelPath(frame).string(), cv::IMREAD_UNCHANGED); }

  static WebDriver* driver_;
  static std::string* start_error_;
  ::org::testing::TestDir dir_;
  std::unique_ptr<AnnotateServer> server_;
};

WebDriver* LabelsPageTest::driver_ = nullptr;
std::string* LabelsPageTest::start_error_ = nullptr;

TEST_F(LabelsPageTest, DrawFloorAndObstaclesSaveExactPng) {
  Open(1);
  EXPECT_EQ(driver_->Execute("return document.getElementById('progress').textContent;"), "1/3");
  // Floor polygon, closed by clicking its first point.
  driver_->PressKeys("p1");
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{5, 5}, {40, 5}, {40, 40}, {5, 40}, {5, 5}}) {
    ClickImage(u, v);
  }
  EXPECT_EQ(Pixel(20, 20), 1);
  // Obstacle instance 2: a polygon closed with Enter.
  driver_->PressKeys("n");
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{50, 10}, {60, 10}, {60, 20}, {50, 20}}) {
    ClickImage(u, v);
  }
  driver_->PressKeys(WebDriver::kEnter);
  // Obstacle instance 3 with a small brush (20 px shrunk by five '[').
  driver_->PressKeys("nb[[[[[");
  EXPECT_EQ(driver_->Execute("return document.getElementById('brush-size-value').textContent;"), "6");
  const auto from = At(10, 44), to = At(30, 44);
  driver_->Drag({from, {(from.first + to.first) / 2, from.second}, to});
  SaveAndWait(1);

  const cv::Mat label = ReadLabel(2);
  ASSERT_FALSE(label.empty()) << LabelPath(2);
  EXPECT_EQ(label.type(), CV_8UC1);
  ASSERT_EQ(label.size(), cv::Size(kW, kH));
  EXPECT_EQ(label.at<uint8_t>(20, 20), 1);   // (row v, column u)
  EXPECT_EQ(label.at<uint8_t>(6, 6), 1);
  EXPECT_EQ(label.at<uint8_t>(38, 38), 1);
  EXPECT_EQ(label.at<uint8_t>(15, 55), 2);
  EXPECT_EQ(label.at<uint8_t>(44, 20), 3);
  EXPECT_EQ(label.at<uint8_t>(2, 2), 0);
  EXPECT_EQ(label.at<uint8_t>(20, 45), 0);
  std::set<int> values;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) values.insert(label.at<uint8_t>(y, x));
  }
  EXPECT_EQ(values, (std::set<int>{0, 1, 2, 3}));
  // The polygon covers pixel centres 5..39 (35 x 35), less what the brush painted over.
  const int floor = cv::countNonZero(label == 1);
  EXPECT_GT(floor, 30 * 30);
  EXPECT_LE(floor, 36 * 36);
  // Pixel centres 50..59 x 10..19; clicks land on whole viewport pixels, so allow one row or column either way.
  EXPECT_GE(cv::countNonZero(label == 2), 9 * 9);
  EXPECT_LE(cv::countNonZero(label == 2), 11 * 11);
  EXPECT_EQ(driver_->Execute("return document.getElementById('progress').textContent;"), "2/3");
  driver_->Screenshot(testing::ArtifactsDir() / "labels_page.png");
}

TEST_F(LabelsPageTest, UndoRedo) {
  Open(2);
  driver_->PressKeys("p1");
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{10, 10}, {50, 10}, {50, 40}}) ClickImage(u, v);
  driver_->PressKeys(WebDriver::kEnter);
  const int painted = Count(1);
  EXPECT_GT(painted, 400);
  driver_->PressKeys("z", WebDriver::kControl);
  EXPECT_EQ(Count(1), 0);
  driver_->PressKeys("y", WebDriver::kControl);
  EXPECT_EQ(Count(1), painted);
  driver_->Click("#undo");
  EXPECT_EQ(Count(1), 0);
  driver_->PressKeys("z", WebDriver::kControl);
  EXPECT_EQ(Count(1), 0);  // nothing left to undo
  driver_->Click("#redo");
  EXPECT_EQ(Count(1), painted);
  SaveAndWait(1);
  EXPECT_EQ(cv::countNonZero(ReadLabel(3) == 1), painted);
}

TEST_F(LabelsPageTest, EditVertexOfClosedPolygon) {
  Open(1);
  driver_->PressKeys("p1");
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{10, 10}, {30, 10}, {30, 30}, {10, 30}}) {
    ClickImage(u, v);
  }
  driver_->PressKeys(WebDriver::kEnter);
  EXPECT_EQ(Pixel(45, 40), 0);
  // Drag the vertex at (30, 30) to (55, 45): the polygon grows towards it.
  driver_->Drag({At(30, 30), At(42, 38), At(55, 45)});
  EXPECT_EQ(Pixel(45, 40), 1);
  EXPECT_EQ(Pixel(12, 12), 1);
  EXPECT_EQ(driver_->Execute("return orgLabels.undoDepth;"), 1);  // one polygon, one undo step
}

TEST_F(LabelsPageTest, FillEraserCopyPreviousAndNext) {
  Open(1);
  driver_->PressKeys("f1");
  ClickImage(20, 20);
  EXPECT_EQ(Count(1), kW * kH);
  driver_->PressKeys("e");
  const auto a = At(5, 5), b = At(25, 5);
  driver_->Drag({a, b});
  EXPECT_EQ(Pixel(15, 5), 0);
  EXPECT_GT(Count(0), 20);
  driver_->PressKeys("z", WebDriver::kControl);
  driver_->PressKeys("z", WebDriver::kControl);
  EXPECT_EQ(Count(1), 0);
  // Copy frame 1's labels (all floor) as a start, then go on to the next frame: it is saved first.
  driver_->PressKeys("c");
  ASSERT_TRUE(driver_->WaitFor("orgLabels.count(1) === " + std::to_string(kW * kH)));
  driver_->PressKeys(WebDriver::kArrowRight);
  ASSERT_TRUE(driver_->WaitFor("orgLabels.ready && orgLabels.index === 2"));
  const cv::Mat label = ReadLabel(2);
  ASSERT_FALSE(label.empty());
  EXPECT_EQ(cv::countNonZero(label == 1), kW * kH);
  EXPECT_EQ(driver_->Execute("return document.getElementById('progress').textContent;"), "2/3");
  // Zoom and opacity respond to their keys.
  const auto before = At(0, 0);
  driver_->PressKeys("++,,");
  const auto after = At(0, 0);
  EXPECT_NE(before, after);
  EXPECT_EQ(driver_->Execute("return document.getElementById('opacity-value').textContent;"), "30");
  EXPECT_EQ(driver_->Execute("return orgLabels.error;"), "");
}

TEST_F(LabelsPageTest, RestoreFirstOfThreeSaves) {
  Open(2);
  std::vector<std::string> files;
  for (const char* keys : {"f1", "f2", "f0"}) {
    driver_->PressKeys(keys);
    ClickImage(20, 20);
    SaveAndWait(static_cast<int>(files.size()) + 1);
    files.push_back(ReadTextFile(LabelPath(3)));
  }
  EXPECT_EQ(Count(0), kW * kH);
  const auto versions = driver_->Execute("return orgLabels.versions;");
  ASSERT_EQ(versions.size(), 2u) << versions.dump();  // the first save had nothing to keep
  // Choose the oldest in the list and press Restore.
  driver_->Execute("document.getElementById('version-list').value = arguments[0];", nlohmann::json::array({versions[1]}));
  driver_->Click("#restore");
  ASSERT_TRUE(driver_->WaitFor("orgLabels.restoredCount === 1 && orgLabels.ready")) << driver_->Execute("return orgLabels.error;");
  EXPECT_EQ(ReadTextFile(LabelPath(3)), files[0]);
  EXPECT_EQ(Count(1), kW * kH);
  EXPECT_EQ(driver_->Execute("return orgLabels.versions.length;"), 3);
  EXPECT_EQ(driver_->Execute("return orgLabels.error;"), "");
  // The secret left the address bar; reloading works with the cookie alone.
  EXPECT_EQ(driver_->Execute("return location.search;"), "");
  driver_->Navigate(server_->BaseUrl() + "?again#frame=0");
  ASSERT_TRUE(driver_->WaitFor("window.orgLabels && orgLabels.ready && orgLabels.index === 0"));
}

}  // namespace
}  // namespace org::annotate
