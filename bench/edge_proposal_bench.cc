// Edges and proposals on the labelled frames of a dataset root (a
// measurement, not a test): which edge stage lets the proposals find the
// obstacles. Use a root that no model was trained on.
//
//   edge_proposal_bench ROOT [--split S] [--working-width 640] [--max-frames N]
//                       [--edge-model M.yml.gz]... [--opencv]
//
// Per edge variant (the gradient edges, then each --edge-model):
//  - boundary precision / recall / F of the thin edges against the label
//    boundaries (any change of label; one pixel wide), a pixel matching
//    within 2 px (distance transform, one-to-many), at the best common
//    threshold (ODS), and the recall of the obstacle outlines alone there;
//  - proposal recall: the share of obstacle instances (8-connected
//    components of label > 1, at least 16 px at the working size) with a
//    proposal of box IoU >= 0.5 / 0.7 among the top 300, 1000 and 3000, by
//    size (< 1000 px or >= 1000 px at 1920x1080) and by obstacle type
//    (from ROOT/sim_<split>.json when the root was rendered);
//  - milliseconds per frame of the edges and of the proposals.
// --opencv: run the models through cv::ximgproc::StructuredEdgeDetection.
// --kappa K, --alpha A, --beta B, --max-aspect R, --mirror-splits K, --no-tighten, --refine-top N,
// --refine-max-boxes, --refine-best-direction: proposal options
// (box_proposals.h).
// --gain G (default 2, EdgeOptions::forest_gain), --fragments W (the
// fragment-mean grouping of edge_fragments.h, 0 = off), --picture F.png (a
// sheet: four frames, each beside every variant's thin edges).

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "detect/box_proposals.h"
#include "detect/edge_map.h"
#include "detect/probability_map.h"
#include "detect/structured_edges.h"

namespace {

using namespace org;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }

struct Instance {
  cv::Rect box;
  double full_area = 0;  // px at the full image size
  std::string type;
};

struct BenchFrame {
  cv::Mat bgr, label;
  std::vector<Instance> instances;
};

// label id -> obstacle type of each sequence, from sim_<split>.json.
std::map<std::string, std::map<int, std::string>> ObstacleTypes(const std::filesystem::path& root, const std::string& split) {
  std::map<std::string, std::map<int, std::string>> types;
  std::ifstream in(root / ("sim_" + split + ".json"));
  if (!in) return types;
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const auto& scene : j["scenes"]) {
    for (const auto& seq : scene["sequences"]) {
      auto& m = types[scene["name"].get<std::string>() + "/" + seq["seq"].get<std::string>()];
      for (const auto& o : seq["obstacles"]) m[o["label"].get<int>()] = o["type"].get<std::string>();
    }
  }
  return types;
}

std::vector<BenchFrame> LoadFrames(const std::filesystem::path& root, const std::string& split, int width, int max_frames) {
  const auto types = ObstacleTypes(root, split);
  std::vector<BenchFrame> frames;
  const Dataset dataset = Dataset::Open(root);
  for (const SequenceId& id : dataset.Sequences(split)) {
    const Sequence seq = Sequence::Open(root, id);
    const auto t = types.find(id.scene + "/" + id.seq);
    for (size_t i = 0; i < seq.size(); ++i) {
      if (!seq.frames()[i].label_path) continue;
      if (max_frames > 0 && static_cast<int>(frames.size()) >= max_frames) return frames;
      BenchFrame f;
      const cv::Mat bgr = seq.ReadImage(i), label = *seq.ReadLabel(i);
      const double s = static_cast<double>(width) / bgr.cols;
      const cv::Size size(width, static_cast<int>(std::lround(bgr.rows * s)));
      cv::resize(bgr, f.bgr, size, 0, 0, cv::INTER_AREA);
      cv::resize(label, f.label, size, 0, 0, cv::INTER_NEAREST);
      const double to_full = (1920.0 * 1080.0) / (static_cast<double>(bgr.cols) * bgr.rows) / (s * s);
      cv::Mat obstacles = f.label > 1, comp, stats, centroids;
      const int n = cv::connectedComponentsWithStats(obstacles, comp, stats, centroids, 8);
      for (int c = 1; c < n; ++c) {
        if (stats.at<int>(c, cv::CC_STAT_AREA) < 16) continue;
        Instance inst;
        inst.box = cv::Rect(stats.at<int>(c, 0), stats.at<int>(c, 1), stats.at<int>(c, 2), stats.at<int>(c, 3));
        inst.full_area = stats.at<int>(c, cv::CC_STAT_AREA) * to_full;
        const cv::Mat mask = comp == c;
        double lo, hi;
        cv::minMaxLoc(f.label, &lo, &hi, nullptr, nullptr, mask);
        inst.type = "?";
        if (t != types.end() && t->second.count(static_cast<int>(hi))) inst.type = t->second.at(static_cast<int>(hi));
        f.instances.push_back(inst);
      }
      frames.push_back(std::move(f));
    }
  }
  return frames;
}

// One pixel wide label boundary: a pixel whose right or lower neighbour differs.
cv::Mat ThinBoundary(const cv::Mat& label, bool obstacles_only) {
  cv::Mat b(label.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y + 1 < label.rows; ++y) {
    for (int x = 0; x + 1 < label.cols; ++x) {
      const uint8_t v = label.at<uint8_t>(y, x), r = label.at<uint8_t>(y, x + 1), d = label.at<uint8_t>(y + 1, x);
      const bool edge = v != r || v != d;
      const bool obstacle = v > 1 || r > 1 || d > 1;
      if (edge && (!obstacles_only || obstacle)) b.at<uint8_t>(y, x) = 255;
    }
  }
  return b;
}

struct Counts {
  int n = 0;
  int hit[3][2] = {};  // top 300 / 1000 / 3000 x IoU 0.5 / 0.7
};

// Thin edges as an 8-bit picture (white = strength 1).
cv::Mat EdgePicture(const detect::EdgeMap& edges) {
  cv::Mat picture;
  edges.strength.convertTo(picture, CV_8U, 255.0);
  cv::cvtColor(~picture, picture, cv::COLOR_GRAY2BGR);
  return picture;
}

void RunVariant(const std::string& name, const detect::EdgeDetector& detector, const std::vector<BenchFrame>& frames,
                const detect::ProposalOptions& proposal_options, std::vector<cv::Mat>* pictures) {
  constexpr int kThresholds = 19;
  std::vector<double> matched_pred(kThresholds), pred(kThresholds), matched_gt(kThresholds), matched_obst(kThresholds);
  double gt = 0, obst = 0, edge_ms = 0, prop_ms = 0, boxes = 0;
  std::map<std::string, Counts> by;
  const int tops[3] = {300, 1000, 3000};
  for (const BenchFrame& f : frames) {
    auto t = Clock::now();
    const detect::EdgeMap edges = detector.Detect(f.bgr);
    edge_ms += Ms(t);
    if (pictures && pictures->size() < 4 && (&f - frames.data()) % std::max<size_t>(1, frames.size() / 4) == 0) {
      pictures->push_back(EdgePicture(edges));
    }
    t = Clock::now();
    detect::ProposalOptions po = proposal_options;
    po.max_boxes = 3000;
    const std::vector<detect::BoxProposal> props = detect::ProposeBoxes(edges, po);
    prop_ms += Ms(t);
    boxes += props.size();
    // Boundary matching within 2 px.
    const cv::Mat g = ThinBoundary(f.label, false), go = ThinBoundary(f.label, true);
    cv::Mat dist_to_gt;
    cv::distanceTransform(~g, dist_to_gt, cv::DIST_L2, 3);
    gt += cv::countNonZero(g);
    obst += cv::countNonZero(go);
    for (int k = 0; k < kThresholds; ++k) {
      const float thr = 0.05f * (k + 1);
      const cv::Mat e = edges.strength > thr;
      cv::Mat dist_to_e;
      cv::distanceTransform(~e, dist_to_e, cv::DIST_L2, 3);
      pred[k] += cv::countNonZero(e);
      matched_pred[k] += cv::countNonZero(e & (dist_to_gt <= 2.0));
      matched_gt[k] += cv::countNonZero(g & (dist_to_e <= 2.0));
      matched_obst[k] += cv::countNonZero(go & (dist_to_e <= 2.0));
    }
    for (const Instance& inst : f.instances) {
      float best[3] = {0, 0, 0};
      for (size_t i = 0; i < props.size(); ++i) {
        const float iou = static_cast<float>(detect::BoxIoU(props[i].box, cv::Rect2f(inst.box)));
        for (int k = 0; k < 3; ++k) {
          if (static_cast<int>(i) < tops[k]) best[k] = std::max(best[k], iou);
        }
      }
      std::vector<std::string> keys = {std::string("all"), std::string(inst.full_area < 1000 ? "size < 1000" : "size >= 1000"),
                                       "type " + inst.type};
      // 4000 px at 640 x 360, the diagnosis's largest bin.
      if (inst.full_area >= 36000) keys.push_back("size >= 36000");
      for (const std::string& key : keys) {
        Counts& c = by[key];
        ++c.n;
        for (int k = 0; k < 3; ++k) {
          c.hit[k][0] += best[k] >= 0.5f;
          c.hit[k][1] += best[k] >= 0.7f;
        }
      }
    }
  }
  int best_k = 0;
  double best_f = -1;
  for (int k = 0; k < kThresholds; ++k) {
    const double p = pred[k] > 0 ? matched_pred[k] / pred[k] : 0, r = gt > 0 ? matched_gt[k] / gt : 0;
    const double fm = p + r > 0 ? 2 * p * r / (p + r) : 0;
    if (fm > best_f) best_f = fm, best_k = k;
  }
  const double p = pred[best_k] > 0 ? matched_pred[best_k] / pred[best_k] : 0, r = matched_gt[best_k] / std::max(1.0, gt);
  const double n = static_cast<double>(frames.size());
  std::printf("\n## %s\n\nboundary (2 px): ODS threshold %.2f  P %.3f  R %.3f  F %.3f  obstacle-outline R %.3f\n",
              name.c_str(), 0.05 * (best_k + 1), p, r, best_f, matched_obst[best_k] / std::max(1.0, obst));
  std::printf("time per frame: edges %.1f ms, proposals %.1f ms; %.0f proposals per frame\n\n", edge_ms / n, prop_ms / n,
              boxes / n);
  std::printf("| instances | n | R@300 .5/.7 | R@1000 .5/.7 | R@3000 .5/.7 |\n|---|---|---|---|---|\n");
  for (const auto& [key, c] : by) {
    std::printf("| %s | %d |", key.c_str(), c.n);
    for (int k = 0; k < 3; ++k) std::printf(" %.1f / %.1f |", 100.0 * c.hit[k][0] / c.n, 100.0 * c.hit[k][1] / c.n);
    std::printf("\n");
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s ROOT [--split S] [--working-width W] [--max-frames N] [--edge-model M]... [--opencv] [--no-gradient]\n", argv[0]);
    return 2;
  }
  std::string split = "train";
  int width = 640, max_frames = 0;
  bool opencv = false, gradient = true;
  std::string picture_path;
  float gain = 2.f, fragments = 0.f;
  detect::ProposalOptions proposal_options;
  std::vector<std::string> models;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--split" && i + 1 < argc) split = argv[++i];
    else if (a == "--working-width" && i + 1 < argc) width = std::stoi(argv[++i]);
    else if (a == "--max-frames" && i + 1 < argc) max_frames = std::stoi(argv[++i]);
    else if (a == "--edge-model" && i + 1 < argc) models.push_back(argv[++i]);
    else if (a == "--opencv") opencv = true;
    else if (a == "--gain" && i + 1 < argc) gain = std::stof(argv[++i]);
    else if (a == "--fragments" && i + 1 < argc) fragments = std::stof(argv[++i]);
    else if (a == "--no-gradient") gradient = false;
    else if (a == "--picture" && i + 1 < argc) picture_path = argv[++i];
    else if (a == "--kappa" && i + 1 < argc) proposal_options.kappa = std::stof(argv[++i]);
    else if (a == "--alpha" && i + 1 < argc) proposal_options.alpha = std::stof(argv[++i]);
    else if (a == "--beta" && i + 1 < argc) proposal_options.beta = std::stof(argv[++i]);
    else if (a == "--max-aspect" && i + 1 < argc) proposal_options.max_aspect_ratio = std::stof(argv[++i]);
    else if (a == "--mirror-splits" && i + 1 < argc) proposal_options.mirror_splits = std::stoi(argv[++i]);
    else if (a == "--no-tighten") proposal_options.tighten = false;
    else if (a == "--refine-top" && i + 1 < argc) proposal_options.refine_top = std::stoi(argv[++i]);
    else if (a == "--refine-max-boxes") proposal_options.refine_at_least_max_boxes = true;
    else if (a == "--refine-best-direction") proposal_options.refine_best_direction = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  try {
    const auto frames = LoadFrames(argv[1], split, width, max_frames);
    size_t instances = 0;
    for (const auto& f : frames) instances += f.instances.size();
    std::printf("# edges and proposals on %s (split %s): %zu labelled frames, %zu obstacle instances, width %d\n",
                argv[1], split.c_str(), frames.size(), instances, width);
    // Columns: the frames, then each variant's thin edges (--picture).
    std::vector<std::vector<cv::Mat>> columns(1);
    for (size_t i = 0; i < frames.size() && columns[0].size() < 4; i += std::max<size_t>(1, frames.size() / 4)) {
      columns[0].push_back(frames[i].bgr);
    }
    auto pictures = [&]() -> std::vector<cv::Mat>* {
      if (picture_path.empty()) return nullptr;
      columns.emplace_back();
      return &columns.back();
    };
    if (gradient) RunVariant("gradient", *detect::CreateEdgeDetector({}), frames, proposal_options, pictures());
    for (const std::string& m : models) {
      RunVariant("structured forest " + m + (opencv ? " (OpenCV)" : ""),
                 detect::StructuredEdgeDetector(m, {opencv, gain, fragments, {}}), frames, proposal_options, pictures());
    }
    if (!picture_path.empty()) {
      std::vector<cv::Mat> rows;
      for (size_t r = 0; r < columns[0].size(); ++r) {
        std::vector<cv::Mat> row;
        for (const auto& c : columns) {
          if (r < c.size()) row.push_back(c[r]);
        }
        cv::Mat joined;
        cv::hconcat(row, joined);
        rows.push_back(joined);
      }
      cv::Mat sheet;
      cv::vconcat(rows, sheet);
      cv::imwrite(picture_path, sheet);
      std::printf("\nwrote %s (rows: frames; columns: image, then each variant's thin edges)\n", picture_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edge_proposal_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
