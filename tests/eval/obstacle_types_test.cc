#include "eval/obstacle_types.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::eval {
namespace {

using ::testing::HasSubstr;
using org::testing::ErrorOf;
using org::testing::TestDir;

// Two scenes as `org sim dataset` writes them (extra fields are ignored).
constexpr const char* kManifest = R"({"generator": "org sim dataset", "scenes": [
  {"name": "71_Office_Marble", "kind": "office", "sequences": [
    {"seq": "001", "frames": 24, "obstacles": [
      {"label": 2, "type": "wallet", "size": 0.098, "centre": [0, 0, 0]},
      {"label": 3, "type": "cable", "size": 0.41}]},
    {"seq": "002", "obstacles": []}]},
  {"name": "72_Office_Plain", "sequences": [{"seq": "001", "obstacles": [{"label": 2, "type": "stool"}]}]}]})";

TEST(ObstacleTypes, Nominal) {
  const ObstacleTypes types = ObstacleTypes::FromJson(nlohmann::json::parse(kManifest), "sim_test.json");
  EXPECT_EQ(types.sequences(), 3u);
  const LabelTypes office = types.Of("71_Office_Marble", "001");
  EXPECT_EQ(TypeOfLabel(office, 2), "wallet");
  EXPECT_EQ(TypeOfLabel(office, 3), "cable");
  EXPECT_EQ(TypeOfLabel(office, 4), "unknown");
  EXPECT_EQ(TypeOfLabel(types.Of("72_Office_Plain", "001"), 2), "stool");
  EXPECT_TRUE(types.Of("71_Office_Marble", "002").empty());
  EXPECT_TRUE(types.Of("99_Nowhere", "001").empty());
}

TEST(ObstacleTypes, ReadForRootOnlyWhenTheFileExists) {
  TestDir dir;
  EXPECT_FALSE(ObstacleTypes::ReadForRoot(dir.path(), "test").has_value());  // a real dataset
  std::ofstream(dir / "sim_test.json") << kManifest;
  const std::optional<ObstacleTypes> types = ObstacleTypes::ReadForRoot(dir.path(), "test");
  ASSERT_TRUE(types.has_value());
  EXPECT_EQ(TypeOfLabel(types->Of("71_Office_Marble", "001"), 3), "cable");
  EXPECT_FALSE(ObstacleTypes::ReadForRoot(dir.path(), "train").has_value());
}

TEST(ObstacleTypes, MalformedFilesNameTheFileAndField) {
  TestDir dir;
  auto error_of = [&](const std::string& text) {
    std::ofstream(dir / "sim_test.json") << text;
    return ErrorOf([&] { ObstacleTypes::ReadForRoot(dir.path(), "test"); });
  };
  EXPECT_THAT(error_of("{\"scenes\": ["), AllOf(HasSubstr("sim_test.json"), HasSubstr("not valid JSON")));
  EXPECT_THAT(error_of("{}"), AllOf(HasSubstr("sim_test.json"), HasSubstr("'scenes'"), HasSubstr("array")));
  EXPECT_THAT(error_of(R"({"scenes": [{"sequences": []}]})"), HasSubstr("'scenes[0].name'"));
  EXPECT_THAT(error_of(R"({"scenes": [{"name": "a", "sequences": [{"seq": "001"}]}]})"),
              HasSubstr("'scenes[0].sequences[0].obstacles'"));
  EXPECT_THAT(error_of(R"({"scenes": [{"name": "a", "sequences": [{"seq": "001", "obstacles": [
                {"label": 2, "type": "box"}, {"label": "3", "type": "box"}]}]}]})"),
              AllOf(HasSubstr("'scenes[0].sequences[0].obstacles[1].label'"), HasSubstr("2..255")));
  EXPECT_THAT(error_of(R"({"scenes": [{"name": "a", "sequences": [{"seq": "001", "obstacles": [{"label": 2}]}]}]})"),
              HasSubstr("'scenes[0].sequences[0].obstacles[0].type'"));
  EXPECT_THAT(error_of(R"({"scenes": [{"name": "a", "sequences": [{"seq": "001", "obstacles": [
                {"label": 2, "type": "box"}, {"label": 2, "type": "cable"}]}]}]})"),
              HasSubstr("listed twice"));
}

}  // namespace
}  // namespace org::eval
