#include "annotate/root_paths.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;

TEST(RootPathsTest, PlainPathsBelowRootAreAccepted) {
  ::org::testing::TestDir dir;
  const fs::path root = dir.path() / "root";
  WriteFileAtomic(root / "image" / "a.png", "x");
  const auto p = ResolveUnderRoot(root, "image/a.png");
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, root / "image" / "a.png");
  EXPECT_TRUE(ResolveUnderRoot(root, "gtCoarse_Segmentation/new/file.png"));  // need not exist yet
  EXPECT_TRUE(IsInsideRoot(root, root));
}

TEST(RootPathsTest, EscapesAreRefusedWithReason) {
  ::org::testing::TestDir dir;
  const fs::path root = dir.path() / "root";
  fs::create_directories(root / "image");
  WriteFileAtomic(dir.path() / "outside" / "secret.png", "s");
  fs::create_symlink(dir.path() / "outside", root / "image" / "link");
  std::string why;
  for (const std::string bad : {"../outside/secret.png", "image/../../outside/secret.png", "/etc/passwd", "./image",
                                "", "image/link/secret.png", "image\\..\\x"}) {
    EXPECT_FALSE(ResolveUnderRoot(root, bad, &why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
  EXPECT_FALSE(IsInsideRoot(root, root / "image" / "link" / "secret.png", &why));
  EXPECT_THAT(why, ::testing::HasSubstr("outside the dataset root"));
  // A sibling whose name starts like the root is not inside it.
  fs::create_directories(dir.path() / "root2");
  EXPECT_FALSE(IsInsideRoot(root, dir.path() / "root2" / "x"));
}

}  // namespace
}  // namespace org::annotate
