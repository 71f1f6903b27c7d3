#include "detect/box_proposals.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/stopwatch.h"
#include "detect/box_area_index.h"
#include "detect/edge_groups.h"
#include "detect/mirror_splits.h"

namespace org::detect {

bool ProposalOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (!(alpha > 0.f && alpha < 1.f)) out << "proposals.alpha must be in (0, 1), got " << alpha << "; ";
  if (!(beta > 0.f && beta <= 1.f)) out << "proposals.beta must be in (0, 1], got " << beta << "; ";
  if (!(eta > 0.f && eta <= 1.f)) out << "proposals.eta must be in (0, 1], got " << eta << "; ";
  if (!(min_score >= 0.f)) out << "proposals.min_score must be >= 0, got " << min_score << "; ";
  if (max_boxes < 1) out << "proposals.max_boxes must be >= 1, got " << max_boxes << "; ";
  if (refine_top < 0) out << "proposals.refine_top must be >= 0, got " << refine_top << "; ";
  if (mirror_splits < 0) out << "proposals.mirror_splits must be >= 0, got " << mirror_splits << "; ";
  if (large_boxes < 0) out << "proposals.large_boxes must be >= 0, got " << large_boxes << "; ";
  if (!(large_min_side > 0.f && large_min_side <= 1.f)) {
    out << "proposals.large_min_side must be in (0, 1], got " << large_min_side << "; ";
  }
  if (tighten_inset_px < 0) out << "proposals.tighten_inset_px must be >= 0, got " << tighten_inset_px << "; ";
  if (!(edge_min_mag >= 0.f && edge_min_mag < 1.f)) out << "proposals.edge_min_mag must be in [0, 1), got " << edge_min_mag << "; ";
  if (!(edge_merge_thr > 0.f)) out << "proposals.edge_merge_thr must be > 0, got " << edge_merge_thr << "; ";
  if (!(cluster_min_mag >= 0.f)) out << "proposals.cluster_min_mag must be >= 0, got " << cluster_min_mag << "; ";
  if (!(max_aspect_ratio >= 1.f)) out << "proposals.max_aspect_ratio must be >= 1, got " << max_aspect_ratio << "; ";
  if (!(min_aspect_ratio >= 1.f && min_aspect_ratio <= max_aspect_ratio)) {
    out << "proposals.min_aspect_ratio must be in [1, max_aspect_ratio (" << max_aspect_ratio << ")], got "
        << min_aspect_ratio << "; ";
  }
  if (!(min_box_area_1080p >= 1.f)) out << "proposals.min_box_area_1080p must be >= 1, got " << min_box_area_1080p << "; ";
  if (!(max_box_area_1080p == 0.f || max_box_area_1080p >= min_box_area_1080p)) {
    out << "proposals.max_box_area_1080p must be 0 (no limit) or >= min_box_area_1080p (" << min_box_area_1080p
        << "), got " << max_box_area_1080p << "; ";
  }
  if (!(gamma > 0.f)) out << "proposals.gamma must be > 0, got " << gamma << "; ";
  if (!(kappa > 0.f)) out << "proposals.kappa must be > 0, got " << kappa << "; ";
  if (why) *why = out.str();
  return out.str().empty();
}

int RefineCount(const ProposalOptions& options) {
  if (options.refine_top == 0) return 0;
  return options.refine_at_least_max_boxes ? std::max(options.refine_top, options.max_boxes) : options.refine_top;
}

float MinBoxArea(const ProposalOptions& options, cv::Size image_size) {
  return options.min_box_area_1080p * static_cast<float>(image_size.area()) / (1920.f * 1080.f);
}

float MaxBoxArea(const ProposalOptions& options, cv::Size image_size) {
  if (options.max_box_area_1080p <= 0.f) return std::numeric_limits<float>::infinity();
  return options.max_box_area_1080p * static_cast<float>(image_size.area()) / (1920.f * 1080.f);
}

ProposalOptions LargeBoxSearchOptions(const ProposalOptions& options, cv::Size image_size) {
  ProposalOptions large = options;
  const float side = options.large_min_side * static_cast<float>(std::min(image_size.width, image_size.height));
  const float area_1080p = side * side * (1920.f * 1080.f) / static_cast<float>(image_size.area());
  large.min_box_area_1080p = std::max(options.min_box_area_1080p, area_1080p);
  large.max_boxes = options.large_boxes;
  large.large_boxes = 0;
  large.mirror_splits = 0;
  return large;
}

bool WithinSizeLimits(float width, float height, const ProposalOptions& options, float min_area, float max_area) {
  const float area = width * height;
  const float aspect = std::max(width / height, height / width);
  return area >= min_area && area <= max_area && aspect <= options.max_aspect_ratio &&
         aspect >= options.min_aspect_ratio && (!options.wide_only || width >= height);
}

namespace {

// Inclusive pixel box: columns c0..c1, rows r0..r1.
struct Box {
  int c0 = 0, r0 = 0, c1 = 0, r1 = 0;
  float score = 0.f;
  int Width() const { return c1 - c0 + 1; }
  int Height() const { return r1 - r0 + 1; }
};

double RectSum(const cv::Mat& iimg, int c0, int r0, int c1, int r1) {
  return iimg.at<double>(r1 + 1, c1 + 1) - iimg.at<double>(r0, c1 + 1) - iimg.at<double>(r1 + 1, c0) +
         iimg.at<double>(r0, c0);
}

float IoU(const Box& a, const Box& b) {
  const int w = std::min(a.c1, b.c1) - std::max(a.c0, b.c0) + 1;
  const int h = std::min(a.r1, b.r1) - std::max(a.r0, b.r0) + 1;
  if (w <= 0 || h <= 0) return 0.f;
  const float inter = static_cast<float>(w) * h;
  return inter / (static_cast<float>(a.Width()) * a.Height() + static_cast<float>(b.Width()) * b.Height() - inter);
}

// Rank pruning: one task in kSampleStride is screened fully to estimate the
// threshold, set kRankOversample times deeper than the boxes needed (then
// deeper when that was too shallow, then min_score).
constexpr int kSampleStride = 8;
// Screening bounds blocks of this many neighbouring windows of a row first.
constexpr int kBlockWindows = 8;
constexpr std::array<double, 2> kRankOversample = {1.3, 2.6};

// Deterministic order: score, then position and size.
bool Better(const Box& a, const Box& b) {
  if (a.score != b.score) return a.score > b.score;
  if (a.r0 != b.r0) return a.r0 < b.r0;
  if (a.c0 != b.c0) return a.c0 < b.c0;
  if (a.r1 != b.r1) return a.r1 < b.r1;
  return a.c1 < b.c1;
}

}  // namespace

// The scorer's precomputed state (EdgeBoxes section 3.2): integral images of
// group magnitudes at their representative pixels and of all edge
// magnitudes, and for each row and column the runs of group ids, so that
// the groups a box side crosses are read off in O(number of runs).
struct EdgeBoxScorer::State {
  int rows = 0, cols = 0;
  EdgeGroups groups;
  cv::Mat group_iimg, edge_iimg;              // CV_64F, (rows+1) x (cols+1)
  // Integral images of group magnitudes at the four corners of each
  // group's bounding box (top left, top right, bottom left, bottom right).
  std::array<cv::Mat, 4> corner_iimg;
  std::vector<int> row_run_offset, row_runs;  // runs of row r: row_runs[row_run_offset[r] ..]
  std::vector<int> col_run_offset, col_runs;
  cv::Mat row_run_index, col_run_index;       // CV_32S: index of the pixel's run within its row / column
  std::vector<float> scale_norm;              // (half width + half height)^-kappa
  // Each group's bounding box (inclusive), by id (index 0 unused).
  std::vector<int> group_x0, group_y0, group_x1, group_y1;
};

struct EdgeBoxScorer::Scratch {
  explicit Scratch(int n) : stamp(n + 1, -1), slot(n + 1, 0) {}
  std::vector<int> stamp, slot;
  std::vector<int> ids;
  std::vector<float> weight;
  std::vector<std::pair<float, int>> heap;
  int token = 0;
};

// Integral images of group magnitudes at their representative pixels and
// of the edge magnitudes above edge_min_mag.
static void BuildMagnitudeIntegrals(const EdgeMap& edges, const ProposalOptions& options, EdgeBoxScorer::State* state) {
  EdgeBoxScorer::State& s = *state;
  const EdgeGroups& g = s.groups;
  cv::Mat group_mag = cv::Mat::zeros(s.rows, s.cols, CV_64F);
  for (int j = 1; j <= g.count(); ++j) group_mag.at<double>(g.rep_y[j], g.rep_x[j]) += g.magnitude[j];
  cv::integral(group_mag, s.group_iimg, CV_64F);
  cv::Mat edge_mag;
  cv::threshold(edges.strength, edge_mag, options.edge_min_mag, 0.0, cv::THRESH_TOZERO);
  cv::integral(edge_mag, s.edge_iimg, CV_64F);
}

// Integral images of group magnitudes at each corner of their bounding box.
static void BuildCornerIntegrals(EdgeBoxScorer::State* state) {
  EdgeBoxScorer::State& s = *state;
  const EdgeGroups& g = s.groups;
  const int n = g.count();
  std::vector<int>& x0 = s.group_x0;
  std::vector<int>& y0 = s.group_y0;
  std::vector<int>& x1 = s.group_x1;
  std::vector<int>& y1 = s.group_y1;
  x0.assign(n + 1, s.cols);
  y0.assign(n + 1, s.rows);
  x1.assign(n + 1, -1);
  y1.assign(n + 1, -1);
  for (int r = 0; r < s.rows; ++r) {
    const int* id = g.ids.ptr<int>(r);
    for (int c = 0; c < s.cols; ++c) {
      const int j = id[c];
      if (j <= 0) continue;
      x0[j] = std::min(x0[j], c);
      x1[j] = std::max(x1[j], c);
      y0[j] = std::min(y0[j], r);
      y1[j] = std::max(y1[j], r);
    }
  }
  for (int k = 0; k < 4; ++k) {
    cv::Mat corner_mag = cv::Mat::zeros(s.rows, s.cols, CV_64F);
    for (int j = 1; j <= n; ++j) {
      if (x1[j] < 0) continue;
      corner_mag.at<double>(k < 2 ? y0[j] : y1[j], k % 2 == 0 ? x0[j] : x1[j]) += g.magnitude[j];
    }
    cv::integral(corner_mag, s.corner_iimg[k], CV_64F);
  }
}

// The runs of group ids along each row, and each pixel's run index.
static void BuildRowRuns(EdgeBoxScorer::State* state) {
  EdgeBoxScorer::State& s = *state;
  const EdgeGroups& g = s.groups;
  s.row_run_index.create(s.rows, s.cols, CV_32S);
  s.row_run_offset.assign(s.rows + 1, 0);
  for (int r = 0; r < s.rows; ++r) {
    s.row_run_offset[r] = static_cast<int>(s.row_runs.size());
    const int* id = g.ids.ptr<int>(r);
    int* index = s.row_run_index.ptr<int>(r);
    int current = 0;
    s.row_runs.push_back(0);
    for (int c = 0; c < s.cols; ++c) {
      if (id[c] != current) {
        current = id[c];
        s.row_runs.push_back(current);
      }
      index[c] = static_cast<int>(s.row_runs.size()) - 1 - s.row_run_offset[r];
    }
  }
  s.row_run_offset[s.rows] = static_cast<int>(s.row_runs.size());
}

// The same along each column (built column by column for contiguous storage).
static void BuildColumnRuns(EdgeBoxScorer::State* state) {
  EdgeBoxScorer::State& s = *state;
  const EdgeGroups& g = s.groups;
  s.col_run_index.create(s.rows, s.cols, CV_32S);
  s.col_run_offset.assign(s.cols + 1, 0);
  for (int c = 0; c < s.cols; ++c) {
    s.col_run_offset[c] = static_cast<int>(s.col_runs.size());
    int cur = 0;
    s.col_runs.push_back(0);
    for (int r = 0; r < s.rows; ++r) {
      const int id = g.ids.at<int>(r, c);
      if (id != cur) {
        cur = id;
        s.col_runs.push_back(cur);
      }
      s.col_run_index.at<int>(r, c) = static_cast<int>(s.col_runs.size()) - 1 - s.col_run_offset[c];
    }
  }
  s.col_run_offset[s.cols] = static_cast<int>(s.col_runs.size());
}

EdgeBoxScorer::EdgeBoxScorer(const EdgeMap& edges, const ProposalOptions& options)
    : options_(options), state_(std::make_shared<State>()) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("proposal options: " + why);
  ORG_CHECK(edges.strength.type() == CV_32FC1 && edges.orientation.type() == CV_32FC1)
      << "edge map must be CV_32F";
  ORG_CHECK(edges.strength.size() == edges.orientation.size()) << "edge strength/orientation sizes differ";
  State& s = *state_;
  s.rows = edges.strength.rows;
  s.cols = edges.strength.cols;
  EdgeGroupOptions group_options;
  group_options.edge_min_mag = options.edge_min_mag;
  group_options.edge_merge_thr = options.edge_merge_thr;
  group_options.cluster_min_mag = options.cluster_min_mag;
  group_options.gamma = options.gamma;
  s.groups = GroupEdges(edges, group_options);

  // Four independent tables, built in parallel.
  cv::parallel_for_(cv::Range(0, 4), [&](const cv::Range& range) {
    for (int task = range.start; task < range.end; ++task) {
      if (task == 0) BuildMagnitudeIntegrals(edges, options, &s);
      if (task == 1) BuildCornerIntegrals(&s);
      if (task == 2) BuildRowRuns(&s);
      if (task == 3) BuildColumnRuns(&s);
    }
  }, 4);
  s.scale_norm.resize(s.rows + s.cols + 2);
  s.scale_norm[0] = 0.f;
  for (size_t i = 1; i < s.scale_norm.size(); ++i) {
    s.scale_norm[i] = std::pow(1.f / static_cast<float>(i), options.kappa);
  }
}

EdgeBoxScorer::~EdgeBoxScorer() = default;

int EdgeBoxScorer::GroupCount() const { return state_->groups.count(); }

// Objectness of the inclusive box, clamped to the image (EdgeBoxes eq. 2-4):
// h = (sum_i w_i m_i - sum of edge magnitude in the centre half box) / (bw/2 + bh/2)^kappa,
// w_i = 1 - max over affinity paths from the groups on the box's sides
// (product of affinities), for the groups whose representative is inside.
//
// UpperBound clamps the box to the image and returns v (*v_out, unnormalised:
// all inside groups' magnitude minus the centre's edge magnitude, where the
// exact score starts) and an O(1) upper bound of the score (0 for boxes too
// small to score). Groups on the sides have weight 0 and the others inside
// lie wholly in the box's interior (groups are 8-connected, the sides
// separate the interior from the outside), so only groups whose bounding
// box lies in the interior count: each of the sums of the groups with one
// given corner of their bounding box in the interior is an upper bound,
// as is v; the bound takes the least, evaluated lazily against `reject`.
static void ClampBox(const EdgeBoxScorer::State& s, Box* box) {
  box->c0 = std::clamp(box->c0, 0, s.cols - 1);
  box->c1 = std::clamp(box->c1, 0, s.cols - 1);
  box->r0 = std::clamp(box->r0, 0, s.rows - 1);
  box->r1 = std::clamp(box->r1, 0, s.rows - 1);
}

static double UpperBound(const EdgeBoxScorer::State& s, Box* box, double reject, double* v_out) {
  ClampBox(s, box);
  const int c0 = box->c0, c1 = box->c1, r0 = box->r0, r1 = box->r1;
  const int bw = (c1 - c0) / 2, bh = (r1 - r0) / 2;
  if (bw + bh < 1) return 0.0;
  const int r0m = r0 + bh / 2, c0m = c0 + bw / 2;
  const double centre = RectSum(s.edge_iimg, c0m, r0m, c0m + bw, r0m + bh);
  const double v = RectSum(s.group_iimg, c0, r0, c1, r1) - centre;
  *v_out = v;
  const double norm = s.scale_norm[bw + bh];
  double bound = v * norm;
  if (bound < reject) return bound;
  if (c1 - c0 < 2 || r1 - r0 < 2) return -centre * norm;  // no interior
  for (const cv::Mat& corner : s.corner_iimg) {
    bound = std::min(bound, (RectSum(corner, c0 + 1, r0 + 1, c1 - 1, r1 - 1) - centre) * norm);
    if (bound < reject) return bound;
  }
  return bound;
}

// Relative margin of the early rejections: a box is rejected only when its
// bound is below thr (1 - 1e-6), so that rounding (the bound and the score
// are summed in different orders, then rounded to float) never rejects a box
// whose score would reach thr.
constexpr double kRejectMargin = 1.0 - 1e-6;

// The exact objectness of *box when it is >= keep_at_least, else 0 (the
// work stops as soon as a bound says so). Screening passes the score
// threshold, refinement the score to beat.
static float ScoreBox(const EdgeBoxScorer::State& s, Box* box, float keep_at_least,
                      EdgeBoxScorer::Scratch* scratch, bool* bounded = nullptr) {
  box->score = 0.f;
  double v = 0;
  const double reject = keep_at_least * kRejectMargin;
  if (UpperBound(s, box, reject, &v) < reject) return 0.f;
  if (bounded) *bounded = true;
  const int c0 = box->c0, c1 = box->c1, r0 = box->r0, r1 = box->r1;
  const float norm = s.scale_norm[(c1 - c0) / 2 + (r1 - r0) / 2];
  const double reject_below = reject / norm;  // in unnormalised units

  const EdgeGroups& g = s.groups;
  auto inside = [&](int j) { return g.rep_x[j] >= c0 && g.rep_x[j] <= c1 && g.rep_y[j] >= r0 && g.rep_y[j] <= r1; };
  EdgeBoxScorer::Scratch& sc = *scratch;
  const int token = ++sc.token;
  sc.ids.clear();
  sc.weight.clear();
  sc.heap.clear();
  auto add = [&](int j, float w) {
    sc.stamp[j] = token;
    sc.slot[j] = static_cast<int>(sc.ids.size());
    sc.ids.push_back(j);
    sc.weight.push_back(w);
    sc.heap.emplace_back(w, sc.slot[j]);
  };
  // Seeds: the groups on the four sides (weight 1: they straddle the box).
  // The inside ones lose all their magnitude, so v minus them is a tighter
  // bound, checked after each side before any path is searched.
  double bound = v;
  auto add_runs = [&](const std::vector<int>& runs, int offset, int first, int last) {
    for (int i = first; i <= last; ++i) {
      const int j = runs[offset + i];
      if (j > 0 && sc.stamp[j] != token) {
        add(j, 1.f);
        if (inside(j)) bound -= g.magnitude[j];
      }
    }
    return bound >= reject_below;
  };
  if (!add_runs(s.row_runs, s.row_run_offset[r0], s.row_run_index.at<int>(r0, c0), s.row_run_index.at<int>(r0, c1)) ||
      !add_runs(s.row_runs, s.row_run_offset[r1], s.row_run_index.at<int>(r1, c0), s.row_run_index.at<int>(r1, c1)) ||
      !add_runs(s.col_runs, s.col_run_offset[c0], s.col_run_index.at<int>(r0, c0), s.col_run_index.at<int>(r1, c0)) ||
      !add_runs(s.col_runs, s.col_run_offset[c1], s.col_run_index.at<int>(r0, c1), s.col_run_index.at<int>(r1, c1))) {
    return 0.f;
  }
  if (sc.ids.empty()) {
    const float score = static_cast<float>(v * norm);
    box->score = score < keep_at_least ? 0.f : score;
    return box->score;
  }
  // Then the strongest connections first (Dijkstra on -log affinity): each
  // weight is final when popped, so the bound keeps falling as inside
  // groups are popped; once below the threshold the box is rejected
  // whatever is left (many windows end so). Seeds were subtracted above.
  // Entries are popped in decreasing (weight, slot): the seeds, (1, slot)
  // in decreasing slot, are merged in from their list rather than through
  // the heap, which holds the others (the same order as one heap of all).
  const int seeds = static_cast<int>(sc.ids.size());
  sc.heap.clear();
  int next_seed = seeds - 1;
  while (next_seed >= 0 || !sc.heap.empty()) {
    std::pair<float, int> top;
    if (next_seed >= 0 && (sc.heap.empty() || sc.heap.front() < std::make_pair(1.f, next_seed))) {
      top = {1.f, next_seed--};
    } else {
      std::pop_heap(sc.heap.begin(), sc.heap.end());
      top = sc.heap.back();
      sc.heap.pop_back();
    }
    const auto [w, slot] = top;
    if (w < sc.weight[slot]) continue;
    const int j = sc.ids[slot];
    if (slot >= seeds && inside(j)) {
      bound -= w * g.magnitude[j];
      if (bound < reject_below) return 0.f;
    }
    for (int k = g.offset[j]; k < g.offset[j + 1]; ++k) {
      const float wq = w * g.affinity[k];
      if (wq < 0.05f) continue;
      const int q = g.neighbour[k];
      if (sc.stamp[q] == token) {
        const int qs = sc.slot[q];
        if (wq > sc.weight[qs]) {
          sc.weight[qs] = wq;
          sc.heap.emplace_back(wq, qs);
          std::push_heap(sc.heap.begin(), sc.heap.end());
        }
      } else if (inside(q)) {
        add(q, wq);
        std::push_heap(sc.heap.begin(), sc.heap.end());
      }
    }
  }
  for (size_t i = 0; i < sc.ids.size(); ++i) {
    if (inside(sc.ids[i])) v -= sc.weight[i] * g.magnitude[sc.ids[i]];
  }
  const float score = static_cast<float>(v * norm);
  box->score = score < keep_at_least ? 0.f : score;
  return box->score;
}

// Coordinate descent on the four sides with halving steps (EdgeBoxes' refinement).
// A move is taken only when it scores more than the box, so each trial is
// scored with the box's score as its threshold: most end at a bound. Each
// side tries one position, then the other when the first does not beat the
// box (the original), or always both (refine_best_direction), keeping the better.
static void RefineBox(const EdgeBoxScorer::State& s, const ProposalOptions& o, float step_ratio, Box* box,
                      EdgeBoxScorer::Scratch* scratch) {
  int r_step = static_cast<int>((box->r1 - box->r0) * step_ratio);
  int c_step = static_cast<int>((box->c1 - box->c0) * step_ratio);
  auto try_side = [&](int Box::*side, int step) {
    Box b = *box;
    b.*side -= step;
    const float to_beat = std::max(o.min_score, box->score);
    ScoreBox(s, &b, to_beat, scratch);
    if (b.score <= box->score || o.refine_best_direction) {
      Box other = *box;
      other.*side += step;
      ScoreBox(s, &other, std::max(to_beat, b.score), scratch);
      if (other.score > b.score) b = other;
    }
    if (b.score > box->score) *box = b;
  };
  while (true) {
    r_step /= 2;
    c_step /= 2;
    if (o.fine_refinement ? (r_step < 1 && c_step < 1) : (r_step <= 2 && c_step <= 2)) break;
    r_step = std::max(1, r_step);
    c_step = std::max(1, c_step);
    try_side(&Box::r0, r_step);
    try_side(&Box::r1, r_step);
    try_side(&Box::c0, c_step);
    try_side(&Box::c1, c_step);
  }
}

float EdgeBoxScorer::Score(const cv::Rect2f& rect) const { return Score(rect, options_.min_score); }

// The objectness of `rect` (rounded to whole pixels) when >= keep_at_least.
static float ScoreRect(const EdgeBoxScorer::State& s, const cv::Rect2f& rect, float keep_at_least,
                       EdgeBoxScorer::Scratch* scratch) {
  Box b;
  b.c0 = static_cast<int>(std::lround(rect.x));
  b.r0 = static_cast<int>(std::lround(rect.y));
  b.c1 = static_cast<int>(std::lround(rect.x + rect.width)) - 1;
  b.r1 = static_cast<int>(std::lround(rect.y + rect.height)) - 1;
  if (b.c1 < b.c0 || b.r1 < b.r0) return 0.f;
  return ScoreBox(s, &b, keep_at_least, scratch);
}

float EdgeBoxScorer::Score(const cv::Rect2f& rect, float keep_at_least) const {
  Scratch scratch(state_->groups.count());
  return ScoreRect(*state_, rect, std::max(keep_at_least, options_.min_score), &scratch);
}

std::vector<float> EdgeBoxScorer::Score(const std::vector<cv::Rect2f>& boxes) const {
  std::vector<float> scores(boxes.size(), 0.f);
  cv::parallel_for_(cv::Range(0, static_cast<int>(boxes.size())), [&](const cv::Range& range) {
    Scratch scratch(state_->groups.count());
    for (int i = range.start; i < range.end; ++i) {
      scores[i] = ScoreRect(*state_, boxes[i], options_.min_score, &scratch);
    }
  }, 8);
  return scores;
}

namespace {

// One row band of sliding windows: size bw x bh, column step kc, top row r.
struct WindowTask {
  int bw, bh, kc, r;
};

// The sliding-window grid (EdgeBoxes section 3.3): one task per (scale,
// aspect ratio, row); the windows of a task lie along one row band, so the
// integral images are read row by row (cache friendly).
std::vector<WindowTask> WindowGrid(const ProposalOptions& o, int rows, int cols, float step_ratio) {
  const float alpha = o.alpha;
  const float scale_step = std::sqrt(1.f / alpha);
  const float ar_step = (1.f + alpha) / (2.f * alpha);
  const float min_area = MinBoxArea(o, cv::Size(cols, rows));
  const float min_size = std::sqrt(std::max(min_area, 4.f));
  // Windows up to a refinement's reach above the largest area (a side moves
  // by at most half the step between scales, so 1 / alpha in area).
  const float max_window_area = MaxBoxArea(o, cv::Size(cols, rows)) / alpha;
  const int ar_radius = static_cast<int>(std::log(o.max_aspect_ratio) / std::log(ar_step * ar_step));
  const int scale_count = static_cast<int>(std::ceil(std::log(std::max(cols, rows) / min_size) / std::log(scale_step)));
  std::vector<WindowTask> tasks;
  for (int si = 0; si < scale_count; ++si) {
    const float size = min_size * std::pow(scale_step, static_cast<float>(si));
    if (size * size > max_window_area) break;
    for (int a = 0; a <= 2 * ar_radius; ++a) {
      const float ar = std::pow(ar_step, static_cast<float>(a - ar_radius));
      // The window's aspect is ar^2; below min_aspect_ratio by more than
      // half a step of the grid's (ar_step^2) it is not searched.
      if (std::max(ar, 1.f / ar) * std::sqrt(ar_step) < std::sqrt(o.min_aspect_ratio)) continue;
      if (o.wide_only && ar < 1.f) continue;
      const int bh = static_cast<int>(size / ar), bw = static_cast<int>(size * ar);
      const int kr = std::max(2, static_cast<int>(bh * step_ratio));
      const int kc = std::max(2, static_cast<int>(bw * step_ratio));
      for (int r = 0; r < rows - bh + kr; r += kr) tasks.push_back({bw, bh, kc, r});
    }
  }
  return tasks;
}

}  // namespace

// Screening of the windows of tasks[i] for the i listed in `task_ids`: the
// windows scoring >= threshold, with their exact scores. Parallel over tasks.
static std::vector<Box> ScreenWindows(const EdgeBoxScorer::State& s, const std::vector<WindowTask>& tasks,
                                      const std::vector<int>& task_ids, float threshold, ProposalStats* counts) {
  std::vector<Box> boxes;
  std::mutex mutex;
  const int n = s.groups.count();
  cv::parallel_for_(cv::Range(0, static_cast<int>(task_ids.size())), [&](const cv::Range& range) {
    EdgeBoxScorer::Scratch scratch(n);
    std::vector<Box> local;
    size_t local_candidates = 0, local_bounded = 0;
    for (int t = range.start; t < range.end; ++t) {
      const WindowTask& task = tasks[task_ids[t]];
      const int windows = (s.cols - task.bw + task.kc + task.kc - 1) / task.kc;  // c = 0, kc, .. < cols - bw + kc
      const int r1 = std::min(task.r + task.bh, s.rows - 1);
      for (int first = 0; first < windows; first += kBlockWindows) {
        const int last = std::min(windows, first + kBlockWindows) - 1;
        local_candidates += last - first + 1;
        // All groups in the block's union bound each window's v; the last
        // window, the most clipped by the image's right side, has the
        // largest normalisation.
        const int c_last = last * task.kc, c1_last = std::min(c_last + task.bw, s.cols - 1);
        const int half_sum = (c1_last - c_last) / 2 + (r1 - task.r) / 2;
        if (half_sum >= 1 && RectSum(s.group_iimg, first * task.kc, task.r, c1_last, r1) * s.scale_norm[half_sum] <
                                 threshold * kRejectMargin) {
          continue;
        }
        for (int i = first; i <= last; ++i) {
          Box b;
          b.c0 = i * task.kc;
          b.r0 = task.r;
          b.c1 = b.c0 + task.bw;
          b.r1 = task.r + task.bh;
          bool passed_bound = false;
          const float score = ScoreBox(s, &b, threshold, &scratch, &passed_bound);
          local_bounded += passed_bound;
          if (score > 0.f) local.push_back(b);
        }
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    boxes.insert(boxes.end(), local.begin(), local.end());
    counts->candidates += local_candidates;
    counts->bounded += local_bounded;
  }, 64);
  return boxes;
}

// Tightening (ProposalOptions::tighten): the bounding box of the groups whose
// bounding box lies in the interior of `box` (the groups its score can
// count), moved `inset` px in on each side, or `box` itself when there is
// none. The first and last rows
// holding a pixel of such a group are found by walking the row runs inward
// from the top and bottom sides; then the columns, between those rows.
static Box TightenBox(const EdgeBoxScorer::State& s, const Box& box, int inset, bool to_border) {
  if (box.c1 - box.c0 < 2 || box.r1 - box.r0 < 2) return box;
  auto interior = [&](int j) {
    return j > 0 && s.group_x0[j] > box.c0 && s.group_x1[j] < box.c1 && s.group_y0[j] > box.r0 &&
           s.group_y1[j] < box.r1;
  };
  auto row_holds = [&](int r) {
    const int offset = s.row_run_offset[r];
    const int last = s.row_run_index.at<int>(r, box.c1 - 1);
    for (int i = s.row_run_index.at<int>(r, box.c0 + 1); i <= last; ++i) {
      if (interior(s.row_runs[offset + i])) return true;
    }
    return false;
  };
  int top = box.r0 + 1;
  while (top < box.r1 && !row_holds(top)) ++top;
  if (top >= box.r1) return box;
  int bottom = box.r1 - 1;
  while (!row_holds(bottom)) --bottom;  // stops at `top` at the latest
  auto column_holds = [&](int c) {
    const int offset = s.col_run_offset[c];
    const int last = s.col_run_index.at<int>(bottom, c);
    for (int i = s.col_run_index.at<int>(top, c); i <= last; ++i) {
      if (interior(s.col_runs[offset + i])) return true;
    }
    return false;
  };
  int left = box.c0 + 1;
  while (!column_holds(left)) ++left;
  int right = box.c1 - 1;
  while (!column_holds(right)) --right;
  if (to_border) {  // ProposalOptions::tighten_to_border
    if (box.r0 == 0 && top == 1) top = 0;
    if (box.c0 == 0 && left == 1) left = 0;
    if (box.r1 == s.rows - 1 && bottom == s.rows - 2) bottom = s.rows - 1;
    if (box.c1 == s.cols - 1 && right == s.cols - 2) right = s.cols - 1;
  }
  Box out = box;
  // The inset keeps at least one pixel in each direction.
  const int inset_c = std::min(inset, (right - left) / 2), inset_r = std::min(inset, (bottom - top) / 2);
  out.c0 = left + inset_c;
  out.r0 = top + inset_r;
  out.c1 = right - inset_c;
  out.r1 = bottom - inset_r;
  return out;
}

// Greedy NMS of boxes sorted by Better at IoU beta (adaptive when eta < 1),
// stopping at max_boxes. Boxes whose areas differ by more than 1/threshold
// cannot overlap more than it, so kept boxes are binned by log area.
static std::vector<Box> GreedyNms(const std::vector<Box>& boxes, const ProposalOptions& o) {
  std::vector<Box> kept;
  float threshold = o.beta;
  if (threshold >= 0.999f) {
    kept.assign(boxes.begin(), boxes.begin() + std::min<size_t>(boxes.size(), o.max_boxes));
    return kept;
  }
  const float log_step = std::log(1.f / o.beta);
  std::vector<std::vector<int>> bins;
  auto bin_of = [&](const Box& b) {
    return static_cast<int>(std::log(static_cast<float>(b.Width()) * b.Height()) / log_step);
  };
  for (const Box& b : boxes) {
    if (static_cast<int>(kept.size()) >= o.max_boxes) break;
    const int bin = bin_of(b);
    const int reach = static_cast<int>(std::ceil(std::log(1.f / threshold) / log_step));
    bool keep = true;
    for (int k = std::max(0, bin - reach); keep && k <= bin + reach; ++k) {
      if (k >= static_cast<int>(bins.size())) break;
      for (int idx : bins[k]) {
        if (IoU(b, kept[idx]) > threshold) {
          keep = false;
          break;
        }
      }
    }
    if (!keep) continue;
    if (bin >= static_cast<int>(bins.size())) bins.resize(bin + 1);
    bins[bin].push_back(static_cast<int>(kept.size()));
    kept.push_back(b);
    if (o.eta < 1.f && threshold > 0.5f) threshold *= o.eta;
  }
  return kept;
}

static bool WithinSizeLimits(const Box& b, const ProposalOptions& o, float min_area, float max_area) {
  return WithinSizeLimits(static_cast<float>(b.Width()), static_cast<float>(b.Height()), o, min_area, max_area);
}

// ProposalOptions::tighten on the boxes NMS kept (in decreasing score): each
// is tightened when that keeps it within the size limits, then NMS runs
// again, as tightening can bring boxes together (several windows around an
// object shrink to the same box). Scores are unchanged, so is the order.
static std::vector<Box> TightenAndSuppress(const EdgeBoxScorer::State& s, const ProposalOptions& o,
                                           std::vector<Box> kept) {
  const float min_area = MinBoxArea(o, cv::Size(s.cols, s.rows));
  const float max_area = MaxBoxArea(o, cv::Size(s.cols, s.rows));
  cv::parallel_for_(cv::Range(0, static_cast<int>(kept.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const Box t = TightenBox(s, kept[i], o.tighten_inset_px, o.tighten_to_border);  // same score
      if (WithinSizeLimits(t, o, min_area, max_area)) kept[i] = t;
    }
  }, 16);
  return GreedyNms(kept, o);
}

// Refinement of the RefineCount best windows, size limits, greedy NMS at
// beta (adaptive when eta < 1) stopping at max_boxes. *complete: NMS
// stopped at max_boxes (rather than running out of boxes).
static std::vector<Box> RefineAndSuppress(const EdgeBoxScorer::State& s, const ProposalOptions& o, float step_ratio,
                                          std::vector<Box> boxes, bool* complete, ProposalStats* stats) {
  using Clock = SteadyClock;
  auto phase = Clock::now();
  std::sort(boxes.begin(), boxes.end(), Better);
  const int refine_count = RefineCount(o);
  const int refine = refine_count > 0 ? std::min<int>(refine_count, static_cast<int>(boxes.size()))
                                      : static_cast<int>(boxes.size());
  const int n = s.groups.count();
  cv::parallel_for_(cv::Range(0, refine), [&](const cv::Range& range) {
    EdgeBoxScorer::Scratch scratch(n);
    for (int i = range.start; i < range.end; ++i) RefineBox(s, o, step_ratio, &boxes[i], &scratch);
  }, 16);
  stats->refine_ms += MillisecondsSince(phase);
  phase = Clock::now();
  const float min_area = MinBoxArea(o, cv::Size(s.cols, s.rows));
  const float max_area = MaxBoxArea(o, cv::Size(s.cols, s.rows));
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(),
                             [&](const Box& b) { return !WithinSizeLimits(b, o, min_area, max_area); }),
              boxes.end());
  std::sort(boxes.begin(), boxes.end(), Better);

  std::vector<Box> kept = GreedyNms(boxes, o);
  *complete = static_cast<int>(kept.size()) >= o.max_boxes;
  stats->nms_ms += MillisecondsSince(phase);
  return kept;
}

std::vector<BoxProposal> EdgeBoxScorer::Propose(ProposalStats* stats) const {
  std::vector<BoxProposal> out = Search(options_, stats);
  const cv::Size size(state_->cols, state_->rows);
  if (options_.large_boxes > 0) {
    BoxAreaIndex proposed;
    for (const BoxProposal& p : out) proposed.Add(p.box);
    const size_t before = out.size();
    for (const BoxProposal& p : Search(LargeBoxSearchOptions(options_, size), nullptr)) {
      if (!proposed.Covers(p.box, options_.beta)) out.push_back(p);
    }
    if (stats) stats->large_added = out.size() - before;
    std::stable_sort(out.begin(), out.end(),
                     [](const BoxProposal& a, const BoxProposal& b) { return a.objectness > b.objectness; });
  }
  if (options_.mirror_splits > 0) out = AddMirrorSplits(*this, options_, size, std::move(out), options_.mirror_splits);
  return out;
}

std::vector<BoxProposal> EdgeBoxScorer::Search(const ProposalOptions& o, ProposalStats* stats) const {
  using Clock = SteadyClock;
  const State& s = *state_;
  const float step_ratio = (1.f - o.alpha) / (1.f + o.alpha);
  const std::vector<WindowTask> tasks = WindowGrid(o, s.rows, s.cols, step_ratio);
  ProposalStats st;
  st.groups = s.groups.count();
  st.threshold = o.min_score;

  // Rank pruning (exact): only the windows ranked high enough to be
  // refined or to reach NMS before it stops matter. Every kSampleStride-th
  // task is screened at min_score; the score of rank k / kSampleStride in
  // that sample estimates T, the score of the k-th window (k = 1.3
  // max(max_boxes, RefineCount)). The rest is screened at T. The result is
  // the one of screening everything at min_score when at least RefineCount
  // windows reach T and NMS stops at max_boxes (every box it looked at
  // scores >= T, all of them present); otherwise the rest is screened
  // again, at the estimate for 2.6 k, then at min_score.
  auto phase = Clock::now();
  const int refine_count = RefineCount(o);
  std::vector<int> sample_ids, rest_ids;
  for (int i = 0; i < static_cast<int>(tasks.size()); ++i) {
    (o.rank_pruning && i % kSampleStride == 0 ? sample_ids : rest_ids).push_back(i);
  }
  std::vector<Box> sample = ScreenWindows(s, tasks, sample_ids, o.min_score, &st);
  // Thresholds to try, decreasing, ending at min_score.
  std::vector<float> thresholds;
  if (o.rank_pruning) {
    const double needed =
        std::max(o.max_boxes, refine_count > 0 ? refine_count : std::numeric_limits<int>::max() / 4);
    std::vector<float> scores(sample.size());
    for (size_t i = 0; i < sample.size(); ++i) scores[i] = sample[i].score;
    std::sort(scores.begin(), scores.end(), std::greater<float>());
    for (double oversample : kRankOversample) {
      const size_t k = static_cast<size_t>(oversample * needed / kSampleStride);
      if (k < scores.size() && scores[k] > o.min_score &&
          (thresholds.empty() || scores[k] < thresholds.back())) {
        thresholds.push_back(scores[k]);
      }
    }
  }
  thresholds.push_back(o.min_score);
  const int refine_needed = refine_count > 0 ? refine_count : std::numeric_limits<int>::max();
  std::vector<Box> boxes, kept;
  float threshold = o.min_score;
  for (size_t attempt = 0; attempt < thresholds.size(); ++attempt) {
    threshold = thresholds[attempt];
    st.retried = attempt > 0;
    boxes = ScreenWindows(s, tasks, rest_ids, threshold, &st);
    for (const Box& b : sample) {
      if (b.score >= threshold) boxes.push_back(b);
    }
    st.screen_ms += MillisecondsSince(phase);
    bool complete = false;
    kept = RefineAndSuppress(s, o, step_ratio, boxes, &complete, &st);
    phase = Clock::now();
    // Exact when NMS filled max_boxes from boxes >= T and the refined ones
    // were the best RefineCount of all; otherwise try the next threshold.
    if (threshold <= o.min_score || (complete && static_cast<int>(boxes.size()) >= refine_needed)) break;
  }
  if (o.tighten) {
    phase = Clock::now();
    kept = TightenAndSuppress(s, o, std::move(kept));
    st.tighten_ms = MillisecondsSince(phase);
  }
  st.threshold = threshold;
  st.scored = boxes.size();
  st.kept = kept.size();
  if (stats) *stats = st;
  std::vector<BoxProposal> out;
  out.reserve(kept.size());
  for (const Box& b : kept) {
    out.push_back({cv::Rect2f(static_cast<float>(b.c0), static_cast<float>(b.r0), static_cast<float>(b.Width()),
                              static_cast<float>(b.Height())),
                   b.score});
  }
  return out;
}

std::vector<BoxProposal> ProposeBoxes(const EdgeMap& edges, const ProposalOptions& options) {
  return EdgeBoxScorer(edges, options).Propose();
}

}  // namespace org::detect
