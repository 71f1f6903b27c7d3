// The ground-pairs page in a real headless Chromium over WebDriver: mark
// five pairs, plus a bad click that the transfer errors flag and that is
// deleted from the list, save, and check ground_pairs.yaml; a screenshot
// of the page.

#include <gtest/gtest.h>

#include "annotate/annotate_server.h"
#include "capture/dataset/ground_pairs.h"
#include "tests/annotate/annotate_fixture.h"
#include "tests/annotate/webdriver.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;
using testing::WebDriver;

constexpr int kW = 64;
constexpr int kH = 48;

// Where a floor point of A shows in B in this test: b = (0.8 ua + 5, 0.8 va + 4).
std::pair<double, double> InB(double u, double v) { return {0.8 * u + 5, 0.8 * v + 4}; }

class PairsPageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string error = driver_.Start();
    ASSERT_TRUE(error.empty()) << error;
    testing::WriteTestDataset(root(), 5, kW, kH);
    GroundPairsSessionOptions session;
    session.root = root();
    session.frame_a = 1;
    session.frame_b = 4;
    AnnotateServerOptions options;
    options.port = 0;
    server_ = AnnotateServer::ForGroundPairs(session, options);
    server_->Start();
  }
  fs::path root() const { return dir_.path() / "root"; }

  void ClickImage(int side, double u, double v) {
    const auto p = driver_.Execute("return orgPairs.imageToClient(arguments[0], arguments[1], arguments[2]);",
                                   {side, u, v});
    driver_.ClickAt(p[0].get<double>(), p[1].get<double>());
  }
  void MarkPair(double ua, double va, double ub, double vb) {
    ClickImage(0, ua, va);
    ClickImage(1, ub, vb);
  }
  int NumPairs() { return driver_.Execute("return orgPairs.pairs.length;").get<int>(); }

  WebDriver driver_;
  ::org::testing::TestDir dir_;
  std::unique_ptr<AnnotateServer> server_;
};

TEST_F(PairsPageTest, MarkFivePairsFlagBadClickAndSaveYaml) {
  driver_.Navigate(server_->Url());
  ASSERT_TRUE(driver_.WaitFor("window.orgPairs && orgPairs.ready"))
      << driver_.Execute("return document.getElementById('status').textContent;");
  const std::vector<std::pair<double, double>> a_points = {{10, 10}, {50, 8}, {55, 40}, {8, 38}, {30, 25}};
  for (int i = 0; i < 4; ++i) {
    const auto [ub, vb] = InB(a_points[i].first, a_points[i].second);
    MarkPair(a_points[i].first, a_points[i].second, ub, vb);
  }
  EXPECT_EQ(NumPairs(), 4);
  // Four pairs: the fit's errors are shown, all small.
  ASSERT_TRUE(driver_.WaitFor("orgPairs.errors && orgPairs.errors.length === 4"));
  for (const auto& e : driver_.Execute("return orgPairs.errors;")) EXPECT_LT(e.get<double>(), 0.5);

  // The fifth pair, then a bad click (8 px off in B): from six pairs on the
  // robust fit can tell which one is off, and the list flags it.
  {
    const auto [ub, vb] = InB(a_points[4].first, a_points[4].second);
    MarkPair(a_points[4].first, a_points[4].second, ub, vb);
    const auto [ub2, vb2] = InB(20, 30);
    MarkPair(20, 30, ub2 + 8, vb2);
  }
  ASSERT_TRUE(driver_.WaitFor("orgPairs.errors && orgPairs.errors.length === 6"));
  ASSERT_TRUE(driver_.WaitFor("document.querySelectorAll('#pairs tr.bad').length === 1"));
  const auto errors = driver_.Execute("return orgPairs.errors;").get<std::vector<double>>();
  EXPECT_EQ(std::max_element(errors.begin(), errors.end()) - errors.begin(), 5);
  EXPECT_NEAR(errors[5], 8.0, 0.5);
  driver_.Screenshot(testing::ArtifactsDir() / "pairs_page_bad_click.png");

  // Delete it from the list: five good pairs remain.
  driver_.Click("#pairs tr.bad button.delete");
  EXPECT_EQ(NumPairs(), 5);
  ASSERT_TRUE(driver_.WaitFor("orgPairs.errors && orgPairs.errors.length === 5"));
  EXPECT_TRUE(driver_.WaitFor("document.querySelectorAll('#pairs tr.bad').length === 0"));
  driver_.PressKeys("s");
  ASSERT_TRUE(driver_.WaitFor("!orgPairs.saving && orgPairs.savedCount === 1"))
      << driver_.Execute("return orgPairs.error;");
  driver_.Screenshot(testing::ArtifactsDir() / "pairs_page.png");

  const GroundPairs gp = GroundPairs::Read(root() / "ground_pairs.yaml");
  ASSERT_EQ(gp.pairs.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    const auto [ub, vb] = InB(a_points[i].first, a_points[i].second);
    EXPECT_NEAR(gp.pairs[i].pixel_a.x(), a_points[i].first, 0.2) << i;
    EXPECT_NEAR(gp.pairs[i].pixel_a.y(), a_points[i].second, 0.2) << i;
    EXPECT_NEAR(gp.pairs[i].pixel_b.x(), ub, 0.2) << i;
    EXPECT_NEAR(gp.pairs[i].pixel_b.y(), vb, 0.2) << i;
  }
  const SequencePaths paths{root(), testing::kTestSequence};
  EXPECT_EQ(fs::canonical(gp.image_a), fs::canonical(paths.ImagePath(1)));
  EXPECT_EQ(fs::canonical(gp.image_b), fs::canonical(paths.ImagePath(4)));
  ASSERT_TRUE(gp.pose_a && gp.pose_b);
  EXPECT_THAT(gp.pose_b->translation, EigenNear(testing::TestPose(4).translation, 1e-9));
  EXPECT_NEAR(AngleBetween(gp.pose_b->rotation, testing::TestPose(4).rotation), 0.0, 1e-9);

  // Reloading the page shows the saved pairs.
  driver_.Navigate(server_->Url());
  ASSERT_TRUE(driver_.WaitFor("window.orgPairs && orgPairs.ready"));
  EXPECT_EQ(NumPairs(), 5);
}

}  // namespace
}  // namespace org::annotate
