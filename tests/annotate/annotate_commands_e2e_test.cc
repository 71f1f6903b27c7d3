// `org annotate ...` end to end: the command line of import and stats,
// `labels` serving until Ctrl+C (SIGINT) with its closing summary, and
// `history` listing and restoring what the server's saves kept.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "tests/annotate/annotate_fixture.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;
using ::org::testing::OrgBinary;
using ::org::testing::RunCommand;

TEST(AnnotateCommandsTest, HelpListsSubcommands) {
  ASSERT_FALSE(OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)";
  std::string out;
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate --help", &out), 0) << out;
  for (const char* sub : {"labels", "ground-pairs", "history", "import", "stats"}) EXPECT_THAT(out, ::testing::HasSubstr(sub));
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate labels --help", &out), 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("--host"));
  EXPECT_THAT(out, ::testing::HasSubstr("127.0.0.1"));
  EXPECT_THAT(out, ::testing::HasSubstr("--allow-host"));
  EXPECT_THAT(out, ::testing::HasSubstr("token"));
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate history --help", &out), 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("--restore"));
}

TEST(AnnotateCommandsTest, ImportThenStats) {
  ::org::testing::TestDir dir;
  const fs::path root = dir.path() / "root";
  testing::WriteTestDataset(root, 3, 20, 10);
  WriteFileAtomic(dir.path() / "p.json", R"({"format": "org-label-polygons/1", "frames": [
      {"split": "train", "scene": "01_Hall", "seq": "001", "frame": 3,
       "polygons": [{"label": 1, "points": [[0, 0], [20, 0], [20, 10], [0, 10]]},
                    {"label": 2, "points": [[0, 0], [5, 0], [5, 2], [0, 2]]}]}]})");
  std::string out;
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate import --polygons " + (dir.path() / "p.json").string() + " --root " +
                           root.string(),
                       &out),
            0)
      << out;
  EXPECT_THAT(out, ::testing::HasSubstr("imported 2 polygon(s) into 1 label file(s)"));
  const cv::Mat label =
      cv::imread(SequencePaths{root, testing::kTestSequence}.LabelPath(3).string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(label == 2), 10);
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate stats " + root.string(), &out), 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("1 of 3 frames labelled in 1 sequence(s)"));
  EXPECT_THAT(out, ::testing::HasSubstr("95.0%"));  // floor share: 190 of 200 pixels
  EXPECT_NE(RunCommand(OrgBinary() + " annotate stats " + root.string() + " --scene none", &out), 0);
  EXPECT_THAT(out, ::testing::HasSubstr("no sequence matches"));
}

TEST(AnnotateCommandsTest, LabelsServesUntilInterrupted) {
  ::org::testing::TestDir dir;
  const fs::path root = dir.path() / "root";
  testing::WriteTestDataset(root, 2, 16, 8);
  int out_pipe[2];
  ASSERT_EQ(::pipe(out_pipe), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::close(out_pipe[0]);
    ::execl(OrgBinary().c_str(), OrgBinary().c_str(), "annotate", "labels", root.c_str(), "--port", "0", nullptr);
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  FILE* out = ::fdopen(out_pipe[0], "r");
  char line[512];
  ASSERT_NE(std::fgets(line, sizeof(line), out), nullptr);
  const std::string first(line);
  const size_t at = first.find("http://127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << first;
  const int port = std::atoi(first.c_str() + at + 17);
  ASSERT_GT(port, 0) << first;
  const size_t token_at = first.find("/?token=");
  ASSERT_NE(token_at, std::string::npos) << first;
  const std::string token = first.substr(token_at + 8, 32);
  httplib::Client client("127.0.0.1", port);
  // Without the printed secret nothing is answered.
  EXPECT_EQ(client.Get("/api/session")->status, 403);
  client.set_default_headers({{"Cookie", "org_annotate_" + std::to_string(port) + "=" + token}});
  for (const char value : {'\1', '\2'}) {
    const auto r = client.Put("/api/frames/1/label", std::string(16 * 8, value), "application/octet-stream");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
  }
  EXPECT_EQ(nlohmann::json::parse(client.Get("/api/session")->body)["labelled"], 1);
  ::kill(pid, SIGINT);
  std::string rest;
  while (std::fgets(line, sizeof(line), out) != nullptr) rest += line;
  std::fclose(out);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << rest;
  EXPECT_THAT(rest, ::testing::HasSubstr("stopped: 2 label(s) saved"));
  EXPECT_THAT(rest, ::testing::HasSubstr("1 request(s) refused"));

  // The second save kept the first: list it and restore it from the shell.
  const fs::path label_path = SequencePaths{root, testing::kTestSequence}.LabelPath(2);
  const std::string name = FrameName("01_Hall", "001", 2);
  std::string listing;
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate history " + root.string() + " --frame 2", &listing), 0) << listing;
  EXPECT_THAT(listing, ::testing::HasSubstr(name + ": 1 saved version(s)"));
  EXPECT_THAT(listing, ::testing::HasSubstr("  1  20"));
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate history " + root.string() + " --frame " + name + " --restore 1", &listing),
            0)
      << listing;
  EXPECT_THAT(listing, ::testing::HasSubstr("restored " + label_path.string()));
  EXPECT_THAT(listing, ::testing::HasSubstr("kept the replaced file"));
  const cv::Mat restored = cv::imread(label_path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(restored.empty());
  EXPECT_EQ(cv::countNonZero(restored == 1), 16 * 8);
  ASSERT_EQ(RunCommand(OrgBinary() + " annotate history " + root.string() + " --frame 2", &listing), 0) << listing;
  EXPECT_THAT(listing, ::testing::HasSubstr("2 saved version(s)"));
  EXPECT_NE(RunCommand(OrgBinary() + " annotate history " + root.string() + " --frame 2 --restore 9", &listing), 0);
  EXPECT_THAT(listing, ::testing::HasSubstr("expected 1..2"));
  EXPECT_NE(RunCommand(OrgBinary() + " annotate history " + root.string() + " --frame 7", &listing), 0);
  EXPECT_THAT(listing, ::testing::HasSubstr("no frame '7'"));
}

}  // namespace
}  // namespace org::annotate
