#include "detect/box_relocalisation.h"

#include <algorithm>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

namespace org::detect {
namespace {

// Which sides of `move` differ from `box` (left, top, right, bottom) and by how much.
std::vector<std::pair<int, int>> SideChanges(const cv::Rect& box, const cv::Rect& move) {
  std::vector<std::pair<int, int>> changes;
  const int sides_box[4] = {box.x, box.y, box.x + box.width, box.y + box.height};
  const int sides_move[4] = {move.x, move.y, move.x + move.width, move.y + move.height};
  for (int s = 0; s < 4; ++s) {
    if (sides_box[s] != sides_move[s]) changes.push_back({s, sides_move[s] - sides_box[s]});
  }
  return changes;
}

TEST(SideMoves, EachSideOutAndInByTheStep) {
  const cv::Rect box(100, 50, 20, 10);
  for (int step : {1, 2}) {
    const std::vector<cv::Rect> moves = SideMoves(box, cv::Size(640, 360), step);
    ASSERT_EQ(moves.size(), 8u);
    std::set<std::pair<int, int>> seen;
    for (const cv::Rect& m : moves) {
      const auto changes = SideChanges(box, m);
      ASSERT_EQ(changes.size(), 1u) << m;
      EXPECT_EQ(std::abs(changes[0].second), step) << m;
      seen.insert(changes[0]);
    }
    EXPECT_EQ(seen.size(), 8u);  // every side, both ways
  }
}

TEST(SideMoves, ClippedToTheImageAndAtLeastTwoPixels) {
  // On the top left corner: the left and top sides cannot move out.
  const std::vector<cv::Rect> corner = SideMoves(cv::Rect(0, 0, 20, 10), cv::Size(640, 360), 1);
  EXPECT_EQ(corner.size(), 6u);
  for (const cv::Rect& m : corner) {
    EXPECT_EQ(m, m & cv::Rect(0, 0, 640, 360));
    EXPECT_NE(m, cv::Rect(0, 0, 20, 10));
  }
  // A 3 x 2 box: moving the top or bottom side in would leave 1 px.
  const std::vector<cv::Rect> thin = SideMoves(cv::Rect(10, 10, 3, 2), cv::Size(640, 360), 1);
  EXPECT_EQ(thin.size(), 6u);
  for (const cv::Rect& m : thin) {
    EXPECT_GE(m.width, 2);
    EXPECT_GE(m.height, 2);
  }
}

ScoredBox Box(int x, int y, int w, int h, float score) {
  ScoredBox b;
  b.work_box = cv::Rect(x, y, w, h);
  b.score = score;
  return b;
}

// The moves of the `count` best proposals, each once, none already in the
// pool, the caller's extra boxes and earlier moves never moved.
TEST(RelocalisationCandidates, MovesTheBestProposalsOnce) {
  std::vector<ScoredBox> scored = {Box(10, 10, 20, 20, 0.9f), Box(11, 10, 19, 20, 0.8f),  // a move of the first
                                   Box(100, 100, 30, 10, 0.7f), Box(200, 100, 30, 10, 0.6f)};
  scored.insert(scored.begin(), Box(300, 200, 10, 10, 0.95f));
  scored[0].extra_index = 0;  // the caller's box: skipped
  RelocalisationOptions options;
  options.count = 2;
  std::vector<size_t> parent;
  const std::vector<cv::Rect> moves = RelocalisationCandidates(scored, cv::Size(640, 360), options, &parent);
  ASSERT_EQ(moves.size(), parent.size());
  std::set<std::tuple<int, int, int, int>> unique;
  for (size_t i = 0; i < moves.size(); ++i) {
    unique.insert({moves[i].x, moves[i].y, moves[i].width, moves[i].height});
    for (const ScoredBox& b : scored) EXPECT_NE(moves[i], b.work_box) << "already in the pool";
    EXPECT_EQ(SideChanges(scored[parent[i]].work_box, moves[i]).size(), 1u);
    EXPECT_TRUE(parent[i] == 1 || parent[i] == 2) << parent[i];
  }
  EXPECT_EQ(unique.size(), moves.size());
  // The two best proposals' 8 moves each, less the one of each that is the
  // other (their left sides are 1 px apart); no other move of one is a move
  // of the other.
  EXPECT_EQ(moves.size(), 8u + 8u - 2u);
  options.count = 0;
  EXPECT_TRUE(RelocalisationCandidates(scored, cv::Size(640, 360), options, &parent).empty());
}

TEST(RelocalisationOptions, Check) {
  RelocalisationOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.step_px = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("step"), std::string::npos) << why;
  o = RelocalisationOptions();
  o.rank_weight = 0.f;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("rank weight"), std::string::npos) << why;
  o = RelocalisationOptions();
  o.count = -1;
  EXPECT_FALSE(o.Check(&why));
}

}  // namespace
}  // namespace org::detect
