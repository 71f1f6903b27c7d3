#include "capture/dataset/ground_pairs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using ::org::testing::ErrorOf;

GroundPairs TestPairs(const fs::path& folder) {
  GroundPairs g;
  g.sequence = folder / "data";
  g.image_a = folder / "data/image/train/S/001/S_001_0000001_image.png";
  g.image_b = "/elsewhere/S_001_0000009_image.png";
  g.pose_a = PlanarPose(0.1, 0.2, 0.3);
  g.pose_b = PlanarPose(0.5, -0.2, 1.0 / 3.0);
  g.pairs = {{Eigen::Vector2d(100.25, 200.5), Eigen::Vector2d(110.125, 190.0 / 3.0)},
             {Eigen::Vector2d(0, 0), Eigen::Vector2d(1919, 1079)}};
  return g;
}

TEST(GroundPairs, RoundTripKeepsValuesAndRelativePaths) {
  testing::TestDir dir;
  const GroundPairs g = TestPairs(dir.path());
  g.Write(dir / "pairs.yaml");
  const std::string text = ReadTextFile(dir / "pairs.yaml");
  EXPECT_THAT(text, HasSubstr("format: org-ground-pairs/1"));
  EXPECT_THAT(text, HasSubstr("image_a: data/image/train/S/001/S_001_0000001_image.png"));  // below: relative
  EXPECT_THAT(text, HasSubstr("image_b: /elsewhere/S_001_0000009_image.png"));            // outside: as given
  const GroundPairs back = GroundPairs::Read(dir / "pairs.yaml");
  EXPECT_EQ(back.image_a, g.image_a);
  EXPECT_EQ(back.image_b, g.image_b);
  EXPECT_EQ(*back.sequence, *g.sequence);
  ASSERT_TRUE(back.pose_a && back.pose_b);
  EXPECT_EQ(back.pose_b->translation, g.pose_b->translation);
  EXPECT_EQ(back.pose_b->rotation.coeffs(), g.pose_b->rotation.coeffs());
  ASSERT_EQ(back.pairs.size(), 2u);
  EXPECT_EQ(back.pairs[0].pixel_b, g.pairs[0].pixel_b);
  EXPECT_EQ(back.pairs[1].pixel_a, g.pairs[1].pixel_a);
}

TEST(GroundPairs, RelativePathsResolveAgainstTheFilesFolder) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "sub/gp.yaml",
                  "format: org-ground-pairs/1\nimage_a: ../a.png\nimage_b: b.png\npairs:\n  - [1, 2, 3, 4]\n");
  const GroundPairs g = GroundPairs::Read(dir / "sub/gp.yaml");
  EXPECT_EQ(g.image_a, dir / "a.png");
  EXPECT_EQ(g.image_b, dir / "sub/b.png");
  EXPECT_FALSE(g.pose_a);
  EXPECT_FALSE(g.sequence);
  // Rewriting keeps them relative.
  g.Write(dir / "sub/gp2.yaml");
  EXPECT_THAT(ReadTextFile(dir / "sub/gp2.yaml"), HasSubstr("image_a: ../a.png"));
  EXPECT_THAT(ReadTextFile(dir / "sub/gp2.yaml"), HasSubstr("image_b: b.png"));
}

TEST(GroundPairs, BadFilesGiveSpecificErrors) {
  testing::TestDir dir;
  const std::string head = "format: org-ground-pairs/1\nimage_a: a.png\nimage_b: b.png\n";
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"format: org-ground-pairs/2\nimage_a: a\nimage_b: b\npairs: []\n", "gp.yaml:1: key 'format': unknown format version 'org-ground-pairs/2'"},
      {"format: org-ground-pairs/1\nimage_b: b\npairs: []\n", "key 'image_a': required key is missing"},
      {head + "pairs:\n  - [1, 2, 3]\n", "gp.yaml:5: key 'pairs[0]': expected 4 numbers [ua, va, ub, vb], got 3"},
      {head + "pairs:\n  - [1, 2, 3, 4]\n  - [1, x, 3, 4]\n", "gp.yaml:6: key 'pairs[1]': expected a finite number, got 'x'"},
      {head + "pairs:\n  - [1, .nan, 3, 4]\n", "key 'pairs[0]': expected a finite number"},
      {head + "pose_a: [0, 0, 0, 0, 0, 0, 1]\npairs: []\n", "key 'pose_a': expected both pose_a and pose_b"},
      {head + "pose_a: [0, 0, 0, 0, 0, 0, 1]\npose_b: [0, 0, 0, 0, 0, 0.5, 1]\npairs: []\n",
       "gp.yaml:5: key 'pose_b': expected [x, y, z, qx, qy, qz, qw] with a unit quaternion"},
      {head + "pose_a: [0, 0, 0, 0, 0, 1]\npose_b: [0, 0, 0, 0, 0, 0, 1]\npairs: []\n",
       "key 'pose_a': expected 7 numbers, got 6"},
  };
  for (const auto& c : cases) {
    WriteFileAtomic(dir / "gp.yaml", c.text);
    EXPECT_THAT(ErrorOf([&] { GroundPairs::Read(dir / "gp.yaml"); }), HasSubstr(c.expected)) << c.text;
  }
}

TEST(GroundPairs, InvalidPairsAreNotWritten) {
  testing::TestDir dir;
  GroundPairs g = TestPairs(dir.path());
  g.Write(dir / "pairs.yaml");
  const std::string before = ReadTextFile(dir / "pairs.yaml");
  g.pairs[1].pixel_b.x() = std::nan("");
  EXPECT_THROW(g.Write(dir / "pairs.yaml"), Error);
  g = TestPairs(dir.path());
  g.pose_b.reset();
  EXPECT_THROW(g.Write(dir / "pairs.yaml"), Error);
  EXPECT_EQ(ReadTextFile(dir / "pairs.yaml"), before);
}

}  // namespace
}  // namespace org
