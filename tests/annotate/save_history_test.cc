#include "annotate/save_history.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;

TEST(SaveHistoryTest, KeepsListsChoosesAndBounds) {
  ::org::testing::TestDir dir;
  const SaveHistory history(dir.path(), 3);
  const fs::path file = dir.path() / "label.png";
  EXPECT_FALSE(history.Keep("train/f", file));  // nothing to keep yet
  for (int i = 0; i < 5; ++i) {
    WriteFileAtomic(file, "v" + std::to_string(i));
    const auto kept = history.Keep("train/f", file);
    ASSERT_TRUE(kept);
    EXPECT_TRUE(IsVersionId(kept->id)) << kept->id;
    EXPECT_EQ(kept->path.extension(), ".png");
    EXPECT_EQ(kept->path.parent_path(), dir.path() / ".org-annotate" / "history" / "train" / "f");
  }
  const auto all = history.List("train/f");
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(ReadTextFile(all[0].path), "v4");
  EXPECT_EQ(ReadTextFile(all[2].path), "v2");
  EXPECT_EQ(history.Choose("train/f", "1").id, all[0].id);
  EXPECT_EQ(history.Choose("train/f", all[2].id).id, all[2].id);
  EXPECT_THROW(history.Choose("train/f", "4"), UsageError);
  EXPECT_THROW(history.Choose("train/f", "0"), UsageError);
  EXPECT_THROW(history.Choose("train/other", "1"), UsageError);
  EXPECT_FALSE(history.Find("train/f", "../../label"));
  EXPECT_FALSE(IsVersionId(".."));
  EXPECT_FALSE(IsVersionId("a/b"));
  EXPECT_EQ(SaveHistory::PairsKey("/x/y/ground_pairs.yaml"), "ground_pairs/ground_pairs.yaml");
}

TEST(SaveHistoryTest, RefusesALinkedHistoryFolder) {
  ::org::testing::TestDir dir;
  fs::create_directories(dir.path() / "root");
  fs::create_directories(dir.path() / "outside");
  fs::create_symlink(dir.path() / "outside", dir.path() / "root" / ".org-annotate");
  WriteFileAtomic(dir.path() / "root" / "f.png", "x");
  const SaveHistory history(dir.path() / "root");
  EXPECT_THROW(history.Keep("train/f", dir.path() / "root" / "f.png"), Error);
  EXPECT_TRUE(fs::is_empty(dir.path() / "outside"));
}

}  // namespace
}  // namespace org::annotate
