#include "detect/box_relocalisation.h"

#include <algorithm>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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

// An outline (edge strength 1) with faint texture dots (0.05, every third
// pixel of every third row) everywhere: the integral image of that edge map.
cv::Mat OutlineIntegral(const cv::Rect& outline, cv::Size size) {
  cv::Mat strength(size, CV_32F, cv::Scalar(0));
  for (int y = 0; y < size.height; y += 3) {
    for (int x = 0; x < size.width; x += 3) strength.at<float>(y, x) = 0.05f;
  }
  cv::rectangle(strength, outline.tl(), outline.br() - cv::Point(1, 1), cv::Scalar(1.f), 1);
  cv::Mat integral;
  cv::integral(strength, integral, CV_64F);
  return integral;
}

// A box with margins of texture around the outline is cut to the outline:
// the texture's rows hold at most 0.65 of the outline's top row's 20, its
// columns 0.5 of the outline's side's 10.35, both under a quarter.
TEST(EdgeTrim, CutsTheFaintMarginsToTheOutline) {
  const cv::Rect outline(30, 20, 20, 10);
  const cv::Mat integral = OutlineIntegral(outline, cv::Size(100, 60));
  EXPECT_EQ(EdgeTrim(cv::Rect(20, 10, 40, 30), integral, 0.25f), outline);
  // A threshold under the texture's share stops at the texture's first and
  // last dots instead.
  EXPECT_EQ(EdgeTrim(cv::Rect(20, 10, 40, 30), integral, 0.01f), cv::Rect(21, 12, 37, 28));
  // A box on the outline already, or one whose first and last rows and
  // columns hold dots of a texture alike everywhere: nothing to cut.
  EXPECT_FALSE(EdgeTrim(outline, integral, 0.25f).has_value());
  EXPECT_FALSE(EdgeTrim(cv::Rect(60, 33, 28, 25), integral, 0.25f).has_value());
  // Outside the image: none.
  EXPECT_FALSE(EdgeTrim(cv::Rect(200, 10, 40, 30), integral, 0.25f).has_value());
}

// With the edge map's integral the best `trim_count` boxes also get their
// trims, with them as their parents, each once.
TEST(RelocalisationCandidates, AddTheEdgeTrimsOfTheBestBoxes) {
  const cv::Rect outline(30, 20, 20, 10);
  const cv::Mat integral = OutlineIntegral(outline, cv::Size(100, 60));
  const std::vector<ScoredBox> scored = {Box(20, 10, 40, 30, 0.9f), Box(26, 16, 28, 18, 0.8f),
                                         Box(55, 5, 40, 50, 0.7f)};
  RelocalisationOptions options;
  options.count = 0;  // no side or share moves
  options.trim_count = 1;
  std::vector<size_t> parent;
  std::vector<cv::Rect> moves = RelocalisationCandidates(scored, cv::Size(100, 60), options, &parent, &integral);
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_EQ(moves[0], outline);
  EXPECT_EQ(parent[0], 0u);
  // The second box trims to the outline too (scored once); the third, on
  // texture alone, to its first and last rows and columns of dots.
  options.trim_count = 3;
  moves = RelocalisationCandidates(scored, cv::Size(100, 60), options, &parent, &integral);
  ASSERT_EQ(moves.size(), 2u);
  EXPECT_EQ(moves[1], cv::Rect(57, 6, 37, 49));
  EXPECT_EQ(parent[1], 2u);
  // Without the integral, no trims.
  EXPECT_TRUE(RelocalisationCandidates(scored, cv::Size(100, 60), options, &parent).empty());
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
  o = RelocalisationOptions();
  o.trim_count = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("trim count"), std::string::npos) << why;
  for (float bad : {0.f, 1.f}) {
    o = RelocalisationOptions();
    o.trim_threshold = bad;
    EXPECT_FALSE(o.Check(&why)) << bad;
    EXPECT_NE(why.find("trim threshold"), std::string::npos) << why;
  }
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
