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
  options.bottom_shares.clear();  // side moves only (the share moves: the next test)
  options.top_shares.clear();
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

// The bottom side in by each bottom share of the height, the top by each top
// share, nothing else moved; too thin a result or no change is dropped.
TEST(ShareMoves, MoveTheBottomAndTopInByTheirShares) {
  const cv::Rect box(100, 50, 30, 40);
  const std::vector<cv::Rect> moves = ShareMoves(box, {0.25f, 0.5f}, {0.25f});
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_EQ(moves[0], cv::Rect(100, 50, 30, 30));  // bottom in by 10 px
  EXPECT_EQ(moves[1], cv::Rect(100, 50, 30, 20));  // by 20 px: the upper half
  EXPECT_EQ(moves[2], cv::Rect(100, 60, 30, 30));  // top in by 10 px
  // 3 px high: a quarter rounds to 1 px (2 px left), a half to 2 px (1 px
  // left: dropped); 0.1 of 3 px rounds to 0 (no move: dropped).
  const std::vector<cv::Rect> thin = ShareMoves(cv::Rect(0, 0, 10, 3), {0.25f, 0.5f, 0.1f}, {0.25f});
  ASSERT_EQ(thin.size(), 2u);
  EXPECT_EQ(thin[0], cv::Rect(0, 0, 10, 2));
  EXPECT_EQ(thin[1], cv::Rect(0, 1, 10, 2));
  EXPECT_TRUE(ShareMoves(box, {}, {}).empty());
}

// With the default shares every moved box also gets its share moves, after
// its side moves and with it as their parent.
TEST(RelocalisationCandidates, AddTheShareMovesOfEachMovedBox) {
  const std::vector<ScoredBox> scored = {Box(10, 10, 40, 40, 0.9f), Box(200, 100, 30, 20, 0.6f)};
  RelocalisationOptions options;
  options.count = 1;
  std::vector<size_t> parent;
  const std::vector<cv::Rect> moves = RelocalisationCandidates(scored, cv::Size(640, 360), options, &parent);
  ASSERT_EQ(moves.size(), 8u + 3u);
  for (size_t p : parent) EXPECT_EQ(p, 0u);
  EXPECT_EQ(moves[8], cv::Rect(10, 10, 40, 30));
  EXPECT_EQ(moves[9], cv::Rect(10, 10, 40, 20));
  EXPECT_EQ(moves[10], cv::Rect(10, 20, 40, 30));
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
  for (float bad : {0.f, 1.f, -0.25f}) {
    o = RelocalisationOptions();
    o.bottom_shares = {0.25f, bad};
    EXPECT_FALSE(o.Check(&why)) << bad;
    EXPECT_NE(why.find("bottom shares"), std::string::npos) << why;
    o = RelocalisationOptions();
    o.top_shares = {bad};
    EXPECT_FALSE(o.Check(&why)) << bad;
    EXPECT_NE(why.find("top shares"), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace org::detect
