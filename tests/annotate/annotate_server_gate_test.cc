// The annotation server refuses requests from elsewhere (request_gate.h):
// a foreign Host, a foreign Origin and a missing or wrong secret are each
// sent to every route of both modes, and the answer is a 403 with a JSON
// error while the label PNGs, ground_pairs.yaml and the history stay byte
// for byte as they were. Also: bodies of the wrong type or size get a clear
// error, and the saves keep the versions they replace (restore through the
// server, bounded count).

#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "annotate/annotate_server.h"
#include "core/atomic_file.h"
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

struct Route {
  std::string method;
  std::string path;
  std::string content_type;  // "" for no body
  std::string body;
};

// Every file below `dir` (recursively) with its bytes.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[e.path().string()] = ReadTextFile(e.path());
  }
  return files;
}

std::string Request(const Route& r, const std::string& headers) {
  std::string text = r.method + " " + r.path + " HTTP/1.1\r\n" + headers;
  if (!r.content_type.empty()) text += "Content-Type: " + r.content_type + "\r\n";
  if (r.method != "GET") text += "Content-Length: " + std::to_string(r.body.size()) + "\r\n";
  return text + "Connection: close\r\n\r\n" + r.body;
}

std::string ErrorIn(const std::string& response) {
  const size_t at = response.find("\r\n\r\n");
  if (at == std::string::npos) return "(no body)";
  try {
    return json::parse(response.substr(at + 4)).at("error").get<std::string>();
  } catch (...) {
    return "(no JSON error: " + response.substr(at + 4, 200) + ")";
  }
}

class GateTest : public ::testing::Test {
 protected:
  fs::path root() const { return dir_.path() / "root"; }
  SequencePaths paths() const { return SequencePaths{root(), kTestSequence}; }
  std::string Host() const { return "Host: 127.0.0.1:" + std::to_string(server_->port()) + "\r\n"; }
  std::string Cookie() const { return "Cookie: " + server_->CookieName() + "=" + server_->token() + "\r\n"; }
  std::string Origin() const { return "Origin: http://127.0.0.1:" + std::to_string(server_->port()) + "\r\n"; }

  // Sends each route three times from elsewhere; each must be refused and
  // leave ROOT as it was.
  void ExpectAllRefused(const std::vector<Route>& routes) {
    const std::string port = std::to_string(server_->port());
    const std::vector<std::pair<std::string, std::string>> intruders = {
        {"foreign Host", "Host: evil.example:" + port + "\r\n" + Cookie() + "Origin: http://evil.example:" + port +
                             "\r\n"},
        {"foreign Host, own origin", "Host: evil.example:" + port + "\r\n" + Cookie() + Origin()},
        {"own Host, other port", "Host: 127.0.0.1:1\r\n" + Cookie()},
        {"foreign Origin", Host() + Cookie() + "Origin: http://evil.example\r\n"},
        {"foreign Referer", Host() + Cookie() + "Referer: http://evil.example/page.html\r\n"},
        {"Origin null", Host() + Cookie() + "Origin: null\r\n"},
        {"no secret", Host() + Origin()},
        {"wrong secret", Host() + Origin() + "Cookie: " + server_->CookieName() + "=" + std::string(32, '0') + "\r\n"},
        {"secret of another port", Host() + Origin() + "Cookie: org_annotate_1=" + server_->token() + "\r\n"},
    };
    const auto before = Snapshot(root());
    ASSERT_FALSE(before.empty());
    for (const Route& route : routes) {
      for (const auto& [what, headers] : intruders) {
        // A foreign Referer only counts on a write (following a link to the printed URL is fine).
        if (what == "foreign Referer" && route.method == "GET") continue;
        const std::string response = RawRequest(server_->port(), Request(route, headers));
        EXPECT_EQ(StatusOf(response), 403) << what << ": " << route.method << " " << route.path << "\n" << response;
        const std::string error = ErrorIn(response);
        EXPECT_TRUE(error.find("refused") != std::string::npos || error.find("secret token") != std::string::npos)
            << what << ": " << route.method << " " << route.path << ": " << error;
        EXPECT_EQ(Snapshot(root()), before) << what << ": " << route.method << " " << route.path;
        EXPECT_EQ(response.find("Set-Cookie"), std::string::npos) << what << ": " << route.path;
      }
      // The same request from the page itself is not refused by the gate.
      const std::string own = RawRequest(server_->port(), Request(route, Host() + Cookie() + Origin()));
      EXPECT_NE(StatusOf(own), 403) << route.method << " " << route.path << "\n" << own;
      EXPECT_LT(StatusOf(own), 500) << route.method << " " << route.path << "\n" << own;
      // Undo what the own request wrote: the next route starts from `before`.
      for (const auto& [path, bytes] : Snapshot(root())) {
        if (before.count(path) == 0) fs::remove(path);
      }
      for (const auto& [path, bytes] : before) WriteFileAtomic(path, bytes);
    }
    EXPECT_EQ(Snapshot(root()), before);
  }

  ::org::testing::TestDir dir_;
  std::unique_ptr<AnnotateServer> server_;
};

class LabelsGateTest : public GateTest {
 protected:
  void SetUp() override {
    testing::WriteTestDataset(root(), 3, kW, kH, {2});
    LabelSessionOptions session;
    session.root = root();
    AnnotateServerOptions options;
    options.port = 0;
    options.max_body_bytes = 64 * 1024;
    server_ = AnnotateServer::ForLabels(session, options);
    server_->Start();
    // One kept version of frame 2, so the history routes have something to refuse.
    const auto client = testing::SessionClient(*server_);
    const auto r = client->Put("/api/frames/1/label", std::string(kW * kH, '\2'), "application/octet-stream");
    ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no response");
    const json versions = json::parse(client->Get("/api/frames/1/history")->body)["versions"];
    ASSERT_EQ(versions.size(), 1u);
    version_ = versions[0]["id"];
  }
  std::string version_;
};

TEST_F(LabelsGateTest, EveryRouteRefusesRequestsFromElsewhere) {
  const std::string image = "image/train/01_Hall/001/" + FrameName("01_Hall", "001", 1) + "_image.png";
  ExpectAllRefused({
      {"GET", "/", "", ""},
      {"GET", "/?token=" + std::string(32, 'f'), "", ""},
      {"GET", "/web/labels.js", "", ""},
      {"GET", "/api/session", "", ""},
      {"GET", "/api/frames/0/image", "", ""},
      {"GET", "/api/frames/1/label", "", ""},
      {"GET", "/api/frames/1/history", "", ""},
      {"GET", "/files/" + image, "", ""},
      {"GET", "/api/nothing", "", ""},
      {"PUT", "/api/frames/1/label", "application/octet-stream", std::string(kW * kH, '\0')},
      {"PUT", "/api/frames/0/label", "application/octet-stream", std::string(kW * kH, '\0')},
      {"POST", "/api/frames/1/history/" + version_ + "/restore", "", ""},
      {"DELETE", "/api/frames/1/label", "", ""},
  });
  EXPECT_GT(server_->Summary().requests_refused, 100);
}

TEST_F(LabelsGateTest, TokenInUrlBecomesCookie) {
  const std::string page = RawRequest(server_->port(), "GET /?token=" + server_->token() + " HTTP/1.1\r\n" + Host() +
                                                           "Connection: close\r\n\r\n");
  ASSERT_EQ(StatusOf(page), 200) << page;
  EXPECT_NE(page.find("Set-Cookie: " + server_->CookieName() + "=" + server_->token() + "; Path=/; HttpOnly; SameSite=Strict"),
            std::string::npos)
      << page;
  // localhost and [::1] are this server too; ?token= works for scripts.
  for (const std::string host : {"localhost", "[::1]", "LOCALHOST"}) {
    const std::string r = RawRequest(server_->port(), "GET /api/session?token=" + server_->token() + " HTTP/1.1\r\nHost: " +
                                                          host + ":" + std::to_string(server_->port()) +
                                                          "\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(StatusOf(r), 200) << host << "\n" << r;
  }
  const std::string no_host =
      RawRequest(server_->port(), "GET /api/session?token=" + server_->token() + " HTTP/1.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(no_host), 403);
}

TEST_F(LabelsGateTest, WrongBodyTypeOrSizeSaysWhatWasExpected) {
  const fs::path label = paths().LabelPath(2);
  const std::string before = ReadTextFile(label);
  const std::string headers = Host() + Cookie() + Origin();
  // What curl --data-binary sends: the right size, but as a form.
  std::string r = RawRequest(server_->port(), Request({"PUT", "/api/frames/1/label", "application/x-www-form-urlencoded",
                                                       std::string(kW * kH, '\1')},
                                                      headers));
  EXPECT_EQ(StatusOf(r), 415) << r;
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("expected Content-Type application/octet-stream"));
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("got 'application/x-www-form-urlencoded'"));
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("40x30"));
  // No Content-Type at all.
  r = RawRequest(server_->port(), Request({"PUT", "/api/frames/1/label", "", std::string(kW * kH, '\1')}, headers));
  EXPECT_EQ(StatusOf(r), 415) << r;
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("got none"));
  // Too short, too long: the sizes expected and sent.
  r = RawRequest(server_->port(),
                 Request({"PUT", "/api/frames/1/label", "application/octet-stream", std::string(100, '\1')}, headers));
  EXPECT_EQ(StatusOf(r), 400) << r;
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("expected 1200 bytes"));
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("got Content-Length 100"));
  // A restore takes no body.
  r = RawRequest(server_->port(),
                 Request({"POST", "/api/frames/1/history/" + version_ + "/restore", "application/json", "{}"}, headers));
  EXPECT_EQ(StatusOf(r), 413) << r;
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("expected no body"));
  EXPECT_EQ(ReadTextFile(label), before);
}

TEST_F(LabelsGateTest, RestoreFirstOfThreeSavesThroughTheServer) {
  const auto client = testing::SessionClient(*server_);
  const fs::path label = paths().LabelPath(3);
  std::vector<std::string> files;  // the label PNG after each save
  for (const char value : {'\1', '\2', '\3'}) {
    std::string body(kW * kH, value);
    body[0] = 0;
    const auto r = client->Put("/api/frames/2/label", body, "application/octet-stream");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    files.push_back(ReadTextFile(label));
  }
  json versions = json::parse(client->Get("/api/frames/2/history")->body)["versions"];
  ASSERT_EQ(versions.size(), 2u) << versions.dump();  // the first save had nothing to keep
  const std::string first = versions[1]["id"];
  EXPECT_EQ(ReadTextFile(root() / ".org-annotate" / "history" / "train" / FrameName("01_Hall", "001", 3) /
                         (first + ".png")),
            files[0]);
  // As the page does: POST with its Origin and cookie, no body.
  const auto r = client->Post("/api/frames/2/history/" + first + "/restore", "", "");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(ReadTextFile(label), files[0]);
  const auto back = client->Get("/api/frames/2/label");
  ASSERT_EQ(back->status, 200);
  EXPECT_EQ(back->body[1], '\1');
  // The third save was kept by the restore: nothing is lost.
  versions = json::parse(client->Get("/api/frames/2/history")->body)["versions"];
  ASSERT_EQ(versions.size(), 3u);
  EXPECT_EQ(ReadTextFile(root() / ".org-annotate" / "history" / "train" / FrameName("01_Hall", "001", 3) /
                         (versions[0]["id"].get<std::string>() + ".png")),
            files[2]);
  EXPECT_EQ(server_->Summary().restored, 1);
  // Unknown or malformed versions.
  EXPECT_EQ(client->Post("/api/frames/2/history/20000101T000000.000000Z/restore", "", "")->status, 404);
  EXPECT_EQ(client->Post("/api/frames/2/history/etc-passwd/restore", "", "")->status, 404);
}

TEST(AnnotateHistoryBoundTest, KeepsAtMostTheConfiguredCount) {
  ::org::testing::TestDir dir;
  testing::WriteTestDataset(dir.path(), 1, 8, 4);
  LabelSessionOptions session;
  session.root = dir.path();
  AnnotateServerOptions options;
  options.port = 0;
  options.history_versions = 3;
  const auto server = AnnotateServer::ForLabels(session, options);
  server->Start();
  const auto client = testing::SessionClient(*server);
  for (int i = 0; i < 6; ++i) {
    const auto r = client->Put("/api/frames/0/label", std::string(32, static_cast<char>(i)), "application/octet-stream");
    ASSERT_TRUE(r && r->status == 200);
  }
  const json versions = json::parse(client->Get("/api/frames/0/history")->body)["versions"];
  ASSERT_EQ(versions.size(), 3u);
  EXPECT_GT(versions[0]["id"].get<std::string>(), versions[1]["id"].get<std::string>());
  // The newest kept is save 5 (value 4).
  const cv::Mat newest = cv::imread((dir.path() / ".org-annotate" / "history" / "train" / FrameName("01_Hall", "001", 1) /
                                     (versions[0]["id"].get<std::string>() + ".png"))
                                        .string(),
                                    cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(newest.empty());
  EXPECT_EQ(newest.at<uint8_t>(0, 0), 4);
}

class PairsGateTest : public GateTest {
 protected:
  void SetUp() override {
    testing::WriteTestDataset(root(), 3, kW, kH, {1});
    GroundPairsSessionOptions session;
    session.root = root();
    session.frame_a = 1;
    session.frame_b = 3;
    AnnotateServerOptions options;
    options.port = 0;
    server_ = AnnotateServer::ForGroundPairs(session, options);
    server_->Start();
    const auto client = testing::SessionClient(*server_);
    for (int i = 0; i < 2; ++i) {
      const auto r = client->Put("/api/pairs", json{{"pairs", {{1, 2, 3, 4 + i}}}}.dump(), "application/json");
      ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no response");
    }
    const json versions = json::parse(client->Get("/api/pairs/history")->body)["versions"];
    ASSERT_EQ(versions.size(), 1u);
    version_ = versions[0]["id"];
  }
  std::string version_;
};

TEST_F(PairsGateTest, EveryRouteRefusesRequestsFromElsewhere) {
  const std::string pairs =
      json{{"pairs", {{1, 2, 3, 4}, {30, 2, 31, 5}, {30, 25, 28, 27}, {2, 26, 4, 25}, {15, 14, 16, 15}}}}.dump();
  ExpectAllRefused({
      {"GET", "/", "", ""},
      {"GET", "/web/pairs.js", "", ""},
      {"GET", "/api/session", "", ""},
      {"GET", "/api/frames/0/image", "", ""},
      {"GET", "/api/pairs", "", ""},
      {"GET", "/api/pairs/history", "", ""},
      {"GET", "/files/ground_pairs.yaml", "", ""},
      {"PUT", "/api/pairs", "application/json", pairs},
      {"POST", "/api/homography", "application/json", pairs},
      {"POST", "/api/pairs/history/" + version_ + "/restore", "", ""},
  });
}

TEST_F(PairsGateTest, JsonBodyOfWrongTypeAndRestore) {
  const std::string before = ReadTextFile(root() / "ground_pairs.yaml");
  const std::string r = RawRequest(
      server_->port(), Request({"PUT", "/api/pairs", "text/plain", json{{"pairs", json::array()}}.dump()},
                               Host() + Cookie() + Origin()));
  EXPECT_EQ(StatusOf(r), 415) << r;
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("expected Content-Type application/json"));
  EXPECT_THAT(ErrorIn(r), ::testing::HasSubstr("got 'text/plain'"));
  EXPECT_EQ(ReadTextFile(root() / "ground_pairs.yaml"), before);
  // Restoring the first save's file brings back its one pair (1, 2, 3, 4).
  const auto client = testing::SessionClient(*server_);
  const auto restored = client->Post("/api/pairs/history/" + version_ + "/restore", "", "");
  ASSERT_TRUE(restored);
  ASSERT_EQ(restored->status, 200) << restored->body;
  const json pairs = json::parse(client->Get("/api/pairs")->body)["pairs"];
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0][3], 4);
}

}  // namespace
}  // namespace org::annotate
