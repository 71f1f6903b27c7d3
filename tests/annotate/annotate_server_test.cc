#include "annotate/annotate_server.h"

#include <atomic>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/dataset/ground_pairs.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/annotate/annotate_fixture.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::kTestSequence;
using testing::RawRequest;
using testing::StatusOf;

constexpr int kW = 40;
constexpr int kH = 30;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::WriteTestDataset(root(), 4, kW, kH, {2});
    AnnotateServerOptions options;
    options.port = 0;
    options.max_body_bytes = 64 * 1024;
    LabelSessionOptions session;
    session.root = root();
    server_ = AnnotateServer::ForLabels(session, options);
    server_->Start();
    client_ = testing::SessionClient(*server_);
  }
  fs::path root() const { return dir_.path() / "root"; }
  SequencePaths paths() const { return SequencePaths{root(), kTestSequence}; }
  std::string Get(const std::string& path) {
    return RawRequest(server_->port(), "GET " + path + " HTTP/1.1\r\n" + testing::SessionHeaders(*server_) +
                                           "Connection: close\r\n\r\n");
  }

  ::org::testing::TestDir dir_;
  std::unique_ptr<AnnotateServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

std::string ErrorOf(const httplib::Result& r) {
  if (!r) return "(no response)";
  try {
    return json::parse(r->body).at("error").get<std::string>();
  } catch (...) {
    return "(no JSON error: " + r->body + ")";
  }
}

TEST_F(ServerTest, BindsLoopbackByDefault) {
  EXPECT_EQ(AnnotateServerOptions{}.host, "127.0.0.1");
  EXPECT_EQ(server_->BaseUrl(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
  EXPECT_EQ(server_->Url(), server_->BaseUrl() + "?token=" + server_->token());
  EXPECT_EQ(server_->token().size(), 32u);
}

TEST_F(ServerTest, SessionListsFramesAndProgress) {
  const auto r = client_->Get("/api/session");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const json j = json::parse(r->body);
  EXPECT_EQ(j["mode"], "labels");
  EXPECT_EQ(j["total"], 4);
  EXPECT_EQ(j["labelled"], 1);
  ASSERT_EQ(j["frames"].size(), 4u);
  EXPECT_EQ(j["frames"][1]["labelled"], true);
  EXPECT_EQ(j["frames"][0]["width"], kW);
  EXPECT_EQ(j["frames"][0]["name"], FrameName(kTestSequence.scene, kTestSequence.seq, 1));
}

TEST_F(ServerTest, ServesEmbeddedPages) {
  const auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("labels.js"), std::string::npos);
  const auto js = client_->Get("/web/labels.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_NE(js->get_header_value("Content-Type").find("javascript"), std::string::npos);
  EXPECT_EQ(client_->Get("/web/nothing.js")->status, 404);
}

TEST_F(ServerTest, SavedLabelIsExactPngAndImagesUntouched) {
  const std::string image_before = ReadTextFile(paths().ImagePath(3));
  std::string body(kW * kH, '\0');
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) body[y * kW + x] = static_cast<char>(x < 10 ? 0 : x < 20 ? 1 : x < 30 ? 2 : 7);
  }
  const auto r = client_->Put("/api/frames/2/label", body, "application/octet-stream");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const cv::Mat label = cv::imread(paths().LabelPath(3).string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(label.empty());
  EXPECT_EQ(label.type(), CV_8UC1);
  ASSERT_EQ(label.size(), cv::Size(kW, kH));
  EXPECT_EQ(label.at<uint8_t>(5, 5), 0);
  EXPECT_EQ(label.at<uint8_t>(5, 15), 1);
  EXPECT_EQ(label.at<uint8_t>(29, 25), 2);
  EXPECT_EQ(label.at<uint8_t>(0, 39), 7);
  EXPECT_EQ(ReadTextFile(paths().ImagePath(3)), image_before);

  const auto back = client_->Get("/api/frames/2/label");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->status, 200);
  EXPECT_EQ(back->body, body);
  EXPECT_EQ(json::parse(client_->Get("/api/session")->body)["labelled"], 2);
  EXPECT_EQ(server_->Summary().labels_saved, 1);
}

TEST_F(ServerTest, UnlabelledFrameAnswers404WithMessage) {
  const auto r = client_->Get("/api/frames/0/label");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("no label"));
}

TEST_F(ServerTest, RefusesPathTraversal) {
  // Outside ROOT, next to it: what a traversal would reach.
  WriteFileAtomic(dir_.path() / "secret.txt", "secret");
  const std::string rel = "image/train/01_Hall/001/" + FrameName("01_Hall", "001", 1) + "_image.png";
  EXPECT_EQ(StatusOf(Get("/files/" + rel)), 200);
  for (const std::string path :
       {"/files/../secret.txt", "/files/image/../../secret.txt", "/files/%2e%2e/secret.txt",
        "/files/%2E%2E%2Fsecret.txt", "/files/image/%2e%2e/%2e%2e/secret.txt", "/files//etc/passwd",
        "/files/%2Fetc%2Fpasswd", "/../secret.txt", "/web/..%2F..%2Fsecret.txt", "/files/./calibration.yaml",
        "/files/image\\..\\..\\secret.txt"}) {
    const std::string response = Get(path);
    const int status = StatusOf(response);
    EXPECT_GE(status, 400) << path;
    EXPECT_LT(status, 500) << path;
    EXPECT_EQ(response.find("secret\r\n"), std::string::npos) << path;
    EXPECT_EQ(response.find("root:"), std::string::npos) << path;
    EXPECT_NE(response.find("\"error\""), std::string::npos) << path << ": " << response;
  }
}

TEST_F(ServerTest, RefusesSymlinkEscapes) {
  WriteFileAtomic(dir_.path() / "secret.png", "secret");
  fs::create_symlink(dir_.path() / "secret.png", root() / "image" / "escape.png");
  const std::string response = Get("/files/image/escape.png");
  EXPECT_EQ(StatusOf(response), 403) << response;
  EXPECT_THAT(response, ::testing::HasSubstr("outside the dataset root"));
  EXPECT_EQ(response.find("secret\r\n"), std::string::npos);

  // A frame's image replaced by a link out of ROOT is not served either.
  fs::remove(paths().ImagePath(4));
  fs::copy_file(paths().ImagePath(3), dir_.path() / "outside.png");
  fs::create_symlink(dir_.path() / "outside.png", paths().ImagePath(4));
  EXPECT_EQ(client_->Get("/api/frames/3/image")->status, 403);
  EXPECT_EQ(client_->Get("/api/frames/2/image")->status, 200);
}

TEST_F(ServerTest, RefusesToSaveThroughLinkedLabelFolder) {
  const fs::path outside = dir_.path() / "elsewhere";
  fs::create_directories(outside);
  const fs::path label_scene_dir = paths().LabelPath(1).parent_path();
  fs::remove_all(label_scene_dir);
  fs::create_symlink(outside, label_scene_dir);
  const auto r = client_->Put("/api/frames/0/label", std::string(kW * kH, '\1'), "application/octet-stream");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("outside the dataset root"));
  EXPECT_TRUE(fs::is_empty(outside));
}

TEST_F(ServerTest, RejectsMalformedRequestsWithMessages) {
  auto put = [&](const std::string& path, const std::string& body) {
    return client_->Put(path, body, "application/octet-stream");
  };
  auto r = put("/api/frames/0/label", std::string(10, '\1'));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("expected 1200 bytes"));
  r = put("/api/frames/abc/label", std::string(kW * kH, '\1'));
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("not a number"));
  r = put("/api/frames/99999999999999999999999/label", std::string(kW * kH, '\1'));
  EXPECT_EQ(r->status, 400);
  r = put("/api/frames/4/label", std::string(kW * kH, '\1'));
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("no frame 4"));
  EXPECT_FALSE(fs::exists(paths().LabelPath(1)));

  // Oversized: larger than the frame's label (and than max_body_bytes, 64 KiB here), refused before it is read.
  r = put("/api/frames/0/label", std::string(200 * 1024, '\1'));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("expected 1200 bytes"));
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("got Content-Length 204800"));

  // Not HTTP at all, and a bad Content-Length.
  EXPECT_EQ(StatusOf(RawRequest(server_->port(), "HELLO\r\n\r\n")), 400);
  const std::string bad_length = RawRequest(
      server_->port(), "PUT /api/frames/0/label HTTP/1.1\r\n" + testing::SessionHeaders(*server_) +
                           "Content-Type: application/octet-stream\r\nContent-Length: abc\r\n\r\n");
  EXPECT_EQ(StatusOf(bad_length), 400) << bad_length;
  EXPECT_THAT(bad_length, ::testing::HasSubstr("not a number of bytes"));
  EXPECT_EQ(client_->Get("/api/nothing")->status, 404);
  EXPECT_GT(server_->Summary().requests_refused, 0);
  EXPECT_FALSE(fs::exists(paths().LabelPath(1)));
}

TEST_F(ServerTest, ConcurrentSavesNeverLeaveAHalfWrittenFile) {
  constexpr int kWriters = 6;
  constexpr int kSavesEach = 12;
  std::atomic<bool> done{false};
  std::atomic<int> reads{0}, bad_reads{0}, failed_saves{0};
  std::thread reader([&] {
    const std::string path = paths().LabelPath(1).string();
    while (!done) {
      if (!fs::exists(path)) continue;
      const cv::Mat label = cv::imread(path, cv::IMREAD_UNCHANGED);
      reads++;
      double lo = 0, hi = 0;
      if (!label.empty()) cv::minMaxLoc(label, &lo, &hi);
      // Each save writes one uniform value: a mixed or undecodable file would be torn.
      if (label.empty() || label.size() != cv::Size(kW, kH) || lo != hi) bad_reads++;
    }
  });
  std::vector<std::thread> writers;
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back([&, w] {
      const auto c = testing::SessionClient(*server_);
      for (int i = 0; i < kSavesEach; ++i) {
        const auto r = c->Put("/api/frames/0/label", std::string(kW * kH, static_cast<char>(w + 1)),
                             "application/octet-stream");
        if (!r || r->status != 200) failed_saves++;
      }
    });
  }
  for (auto& t : writers) t.join();
  done = true;
  reader.join();
  EXPECT_EQ(failed_saves, 0);
  EXPECT_EQ(bad_reads, 0) << "of " << reads << " reads";
  EXPECT_GT(reads, 0);
  EXPECT_EQ(server_->Summary().labels_saved, kWriters * kSavesEach);
  for (const auto& e : fs::directory_iterator(paths().LabelPath(1).parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

class PairsServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::WriteTestDataset(root(), 5, kW, kH);
    GroundPairsSessionOptions session;
    session.root = root();
    session.frame_a = 2;
    session.frame_b = 5;
    AnnotateServerOptions options;
    options.port = 0;
    server_ = AnnotateServer::ForGroundPairs(session, options);
    server_->Start();
    client_ = testing::SessionClient(*server_);
  }
  fs::path root() const { return dir_.path() / "root"; }
  httplib::Result Send(const std::string& method, const std::string& path, const json& body) {
    if (method == "PUT") return client_->Put(path, body.dump(), "application/json");
    return client_->Post(path, body.dump(), "application/json");
  }
  ::org::testing::TestDir dir_;
  std::unique_ptr<AnnotateServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(PairsServerTest, SavesGroundPairsWithOdometryPoses) {
  const json pairs = {{1, 2, 3, 4}, {10.5, 20.25, 11, 21}, {30, 5, 29, 6}};
  const auto r = Send("PUT", "/api/pairs", {{"pairs", pairs}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const GroundPairs gp = GroundPairs::Read(root() / "ground_pairs.yaml");
  ASSERT_EQ(gp.pairs.size(), 3u);
  EXPECT_DOUBLE_EQ(gp.pairs[1].pixel_a.x(), 10.5);
  EXPECT_DOUBLE_EQ(gp.pairs[1].pixel_a.y(), 20.25);
  EXPECT_DOUBLE_EQ(gp.pairs[2].pixel_b.y(), 6);
  EXPECT_EQ(gp.image_a.filename(), FrameName("01_Hall", "001", 2) + "_image.png");
  EXPECT_EQ(gp.image_b.filename(), FrameName("01_Hall", "001", 5) + "_image.png");
  ASSERT_TRUE(gp.pose_a && gp.pose_b);
  EXPECT_THAT(gp.pose_a->translation, EigenNear(testing::TestPose(2).translation, 1e-9));
  EXPECT_THAT(gp.pose_b->translation, EigenNear(testing::TestPose(5).translation, 1e-9));
  EXPECT_NEAR(AngleBetween(gp.pose_b->rotation, testing::TestPose(5).rotation), 0.0, 1e-9);

  // Reopening the page gets the saved pairs back.
  const json back = json::parse(client_->Get("/api/pairs")->body);
  EXPECT_EQ(back["pairs"].size(), 3u);
}

TEST_F(PairsServerTest, HomographyTransferErrors) {
  // b = H a with H a scaling and shift: exact pairs fit with ~0 error, a bad click stands out.
  json pairs = json::array();
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{2, 3}, {30, 4}, {28, 25}, {5, 22}, {15, 12}}) {
    pairs.push_back({u, v, 0.8 * u + 3, 0.9 * v + 1});
  }
  auto r = Send("POST", "/api/homography", {{"pairs", pairs}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  json fit = json::parse(r->body);
  ASSERT_EQ(fit["errors"].size(), 5u);
  for (const auto& e : fit["errors"]) EXPECT_LT(e.get<double>(), 1e-3);
  EXPECT_NEAR(fit["H"][0].get<double>(), 0.8, 1e-6);

  pairs.push_back({20, 20, 0.8 * 20 + 3 + 8, 0.9 * 20 + 1});
  fit = json::parse(Send("POST", "/api/homography", {{"pairs", pairs}})->body);
  std::vector<double> errors = fit["errors"].get<std::vector<double>>();
  ASSERT_EQ(errors.size(), 6u);
  // The robust fit ignores the bad click: it alone shows its 8 px error.
  EXPECT_NEAR(errors[5], 8.0, 1e-3);
  for (int i = 0; i < 5; ++i) EXPECT_LT(errors[i], 1e-3) << i;

  pairs.erase(pairs.begin() + 3, pairs.end());
  r = Send("POST", "/api/homography", {{"pairs", pairs}});
  EXPECT_EQ(r->status, 422);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("at least 4"));
}

TEST_F(PairsServerTest, RejectsMalformedPairs) {
  auto r = client_->Put("/api/pairs", "{not json", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("malformed JSON"));
  r = Send("PUT", "/api/pairs", {{"pairs", {{1, 2, 3}}}});
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("pairs[0]"));
  r = Send("PUT", "/api/pairs", {{"pairs", {{1, 2, 3, "x"}}}});
  EXPECT_EQ(r->status, 400);
  r = Send("PUT", "/api/pairs", {{"pairs", {{1, 2, 3, 400}}}});
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorOf(r), ::testing::HasSubstr("outside its image"));
  r = Send("PUT", "/api/pairs", json{{"points", json::array()}});
  EXPECT_EQ(r->status, 400);
  EXPECT_FALSE(fs::exists(root() / "ground_pairs.yaml"));
  // Label saving does not exist in this mode.
  EXPECT_EQ(client_->Put("/api/frames/0/label", std::string(kW * kH, '\1'), "application/octet-stream")->status, 404);
}

TEST(AnnotateServerOptionsTest, CheckAndSessionErrors) {
  std::string why;
  AnnotateServerOptions o;
  EXPECT_TRUE(o.Check(&why));
  o.port = 70000;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("port"));
  ::org::testing::TestDir dir;
  testing::WriteTestDataset(dir.path(), 3, kW, kH);
  GroundPairsSessionOptions session;
  session.root = dir.path();
  session.frame_a = 1;
  session.frame_b = 9;
  try {
    AnnotateServer::ForGroundPairs(session, AnnotateServerOptions{});
    ADD_FAILURE() << "expected a UsageError for a missing frame";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no frame 9"));
  }
  session.frame_b = 1;
  EXPECT_THROW(AnnotateServer::ForGroundPairs(session, AnnotateServerOptions{}), UsageError);
}

}  // namespace
}  // namespace org::annotate
