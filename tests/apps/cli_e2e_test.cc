// The `org` command's global behaviour: help, version, exit codes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/version.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::HasSubstr;

std::string Org(const std::string& args, int* status) {
  std::string output;
  *status = testing::RunCommand(testing::OrgBinary() + " " + args, &output);
  return output;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(testing::OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)"; }
};

TEST_F(Cli, HelpListsSubcommands) {
  int status = -1;
  const std::string out = Org("--help", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_THAT(out, HasSubstr("dataset"));
  EXPECT_THAT(out, HasSubstr("--version"));
  EXPECT_THAT(out, HasSubstr("--quiet"));
  const std::string dataset = Org("dataset --help", &status);
  EXPECT_EQ(status, 0);
  EXPECT_THAT(dataset, HasSubstr("info"));
  EXPECT_THAT(dataset, HasSubstr("check"));
  const std::string check = Org("dataset check --help", &status);
  EXPECT_EQ(status, 0);
  EXPECT_THAT(check, HasSubstr("--quick"));
  EXPECT_THAT(check, HasSubstr("Exits 0 when clean, 1 otherwise"));
}

TEST_F(Cli, Version) {
  int status = -1;
  const std::string out = Org("--version", &status);
  EXPECT_EQ(status, 0);
  EXPECT_THAT(out, HasSubstr(std::string("org ") + kVersion));
}

TEST_F(Cli, UsageErrorsExitWith2) {
  int status = -1;
  Org("no-such-command", &status);
  EXPECT_EQ(status, 2);
  Org("", &status);  // a subcommand is required
  EXPECT_EQ(status, 2);
  Org("dataset info --no-such-flag x", &status);
  EXPECT_EQ(status, 2);
  Org("dataset info", &status);  // roots are required
  EXPECT_EQ(status, 2);
  // org eval checks its own required flags (so that `org eval proposals` parses).
  EXPECT_THAT(Org("eval", &status), HasSubstr("dataset root"));
  EXPECT_EQ(status, 2);
  testing::TestDir dir;
  EXPECT_THAT(Org("eval " + dir.path().string() + " -o " + (dir / "out").string(), &status),
              HasSubstr("--model is required"));
  EXPECT_EQ(status, 2);
  EXPECT_THAT(Org("eval proposals " + dir.path().string(), &status), HasSubstr("--proposals"));
  EXPECT_EQ(status, 2);
}

TEST_F(Cli, MissingDatasetExitsWith1AndSaysWhy) {
  testing::TestDir dir;
  int status = -1;
  const std::string missing = (dir / "nothing-here").string();
  const std::string out = Org("dataset info " + missing, &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_THAT(out, HasSubstr(missing + ": no such file or folder"));
  const std::string check = Org("dataset check " + missing, &status);
  EXPECT_EQ(status, 1) << check;
  EXPECT_THAT(check, HasSubstr(missing + ": no such file or folder"));
}

}  // namespace
}  // namespace org
