#include "eval/miss_diagnosis.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <iomanip>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/box_features.h"
#include "detect/probability_map.h"
#include "detect/training_samples.h"
#include "eval/instance_breakdown.h"

namespace org::eval {

// The detector's types this file works with.
using detect::FrameResult;
using detect::InstanceOverlap;
using detect::LabelInstances;
using detect::ObstacleInstancesOfLabel;
using detect::ScoredBox;
using detect::ToPixelRect;

namespace {

float MedianOver(const cv::Mat& map, const cv::Mat& mask) {
  std::vector<float> v;
  for (int y = 0; y < map.rows; ++y) {
    const float* m = map.ptr<float>(y);
    const uint8_t* k = mask.ptr<uint8_t>(y);
    for (int x = 0; x < map.cols; ++x) {
      if (k[x]) v.push_back(m[x]);
    }
  }
  if (v.empty()) return 0;
  // Found at t iff more than half exceed t: the value at rank floor(n/2) from the top decides.
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + k, v.end(), std::greater<float>());
  return v[k];
}

cv::Mat Grown(const cv::Mat& mask, int px) {
  if (px <= 0) return mask.clone();
  cv::Mat out;
  cv::dilate(mask, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * px + 1, 2 * px + 1)));
  return out;
}

}  // namespace

double BestPossibleBoxIoU(const cv::Mat& mask, const cv::Rect& box) {
  ORG_CHECK(mask.type() == CV_8U) << "diagnosis: the instance mask must be 8-bit";
  const cv::Rect b = box & cv::Rect(0, 0, mask.cols, mask.rows);
  if (b.area() <= 0) return 0;
  cv::Mat ii;
  cv::integral(mask(b) != 0, ii, CV_32S);  // 255 per pixel
  const int area = ii.at<int>(b.height, b.width) / 255;
  if (area == 0) return 0;
  const int step = std::max(1, (std::max(b.width, b.height) + 47) / 48);
  double best = 0;
  for (int x0 = 0; x0 < b.width; x0 += step) {
    for (int x1 = b.width; x1 > x0; x1 -= step) {
      for (int y0 = 0; y0 < b.height; y0 += step) {
        for (int y1 = b.height; y1 > y0; y1 -= step) {
          const int in = (ii.at<int>(y1, x1) - ii.at<int>(y0, x1) - ii.at<int>(y1, x0) + ii.at<int>(y0, x0)) / 255;
          best = std::max(best, static_cast<double>(in) / ((x1 - x0) * (y1 - y0) + area - in));
        }
      }
    }
  }
  return best;
}

const std::array<const char*, 4> kSizeBinNames = {"<300", "300-1k", "1k-4k", ">=4k"};

int SizeBin(int area_px) {
  if (area_px < 300) return 0;
  if (area_px < 1000) return 1;
  if (area_px < 4000) return 2;
  return 3;
}

bool DiagnosisOptions::Check(std::string* why) const {
  if (!(good_iou > 0 && good_iou <= 1)) {
    if (why) *why = "diagnosis.good_iou must be in (0, 1]";
    return false;
  }
  if (halo_px < 0 || wall_px < 0) {
    if (why) *why = "diagnosis: halo_px and wall_px must be >= 0";
    return false;
  }
  return true;
}

std::string MissCauseToString(MissCause c) {
  switch (c) {
    case MissCause::kFound: return "found";
    case MissCause::kNoBoxFits: return "no box fits";
    case MissCause::kNoProposal: return "no proposal";
    case MissCause::kLowScore: return "low score";
    case MissCause::kNotInMap: return "not in map";
    case MissCause::kBelowThreshold: return "map below threshold";
  }
  return "?";
}

std::string BlobPlaceToString(BlobPlace p) {
  switch (p) {
    case BlobPlace::kHalo: return "near obstacle";
    case BlobPlace::kWall: return "at wall";
    case BlobPlace::kFloor: return "floor";
  }
  return "?";
}

MissDiagnosis::MissDiagnosis(DiagnosisOptions options, float map_min_score)
    : options_(options), map_min_score_(map_min_score) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError(why);
}

void MissDiagnosis::AddFrame(const FrameResult& result, const cv::Mat& label, const std::string& name,
                            const LabelTypes* types) {
  ORG_CHECK(label.type() == CV_8U && label.size() == result.probability.size())
      << "diagnosis: label must be 8-bit at the map's size";
  const size_t frame = maps_.size();
  const cv::Size size = label.size();
  const ObstacleInstancesOfLabel gt = LabelInstances(label);
  const InstanceOverlap overlap(label, gt);
  std::vector<cv::Rect> boxes, map_boxes;
  for (const ScoredBox& b : result.boxes) {
    if (b.extra_index < 0) boxes.push_back(ToPixelRect(b.box, size));
  }
  for (const ScoredBox& b : result.map_boxes) map_boxes.push_back(ToPixelRect(b.box, size));
  const std::vector<int> majority =
      types ? MajorityLabels(label, gt.components, static_cast<int>(gt.boxes.size()) + 1) : std::vector<int>();
  for (size_t k = 0; k < gt.boxes.size(); ++k) {
    InstanceRecord rec;
    if (types) rec.type = TypeOfLabel(*types, majority[k + 1]);
    rec.frame = frame;
    rec.area_px = gt.areas[k];
    rec.box = gt.boxes[k];
    rec.fill = static_cast<float>(rec.area_px) / std::max(1, rec.box.area());
    size_t j = 0;
    for (const ScoredBox& b : result.boxes) {
      if (b.extra_index >= 0) continue;
      const double box_iou = detect::BoxIoU(cv::Rect2f(boxes[j]), cv::Rect2f(rec.box));
      rec.best_box_iou = std::max(rec.best_box_iou, box_iou);
      if (box_iou >= options_.good_iou) rec.best_box_score = std::max(rec.best_box_score, b.score);
      const double iou = overlap.IoU(boxes[j++], static_cast<int>(k));
      rec.best_proposal_iou = std::max(rec.best_proposal_iou, iou);
      if (iou >= options_.good_iou && b.score > rec.best_score) {
        rec.best_score = b.score;
        rec.good_box_has_geometry = b.geometry.valid();
      }
    }
    for (const cv::Rect& r : map_boxes) rec.in_map = rec.in_map || overlap.IoU(r, static_cast<int>(k)) >= options_.good_iou;
    const cv::Mat mask = gt.components == static_cast<int>(k + 1);
    rec.map_median = MedianOver(result.probability, mask);
    rec.best_possible_iou = BestPossibleBoxIoU(mask, rec.box);
    instances_.push_back(rec);
  }
  cv::Mat map16;
  result.probability.convertTo(map16, CV_16U, 65535.0);
  maps_.push_back(map16);
  names_.push_back(name);
  labels_.push_back(label.clone());
}

DiagnosisSummary MissDiagnosis::Finish(double threshold) const {
  DiagnosisSummary s;
  s.threshold = threshold;
  s.frames = maps_.size();
  s.frame_names = names_;
  s.instances = instances_;
  for (const InstanceRecord& r : instances_) {
    MissCause c = MissCause::kFound;
    if (!(r.map_median > threshold)) {
      if (r.best_score < 0 && r.best_possible_iou < options_.good_iou) c = MissCause::kNoBoxFits;
      else if (r.best_score < 0) c = MissCause::kNoProposal;
      else if (!(r.best_score > map_min_score_)) c = MissCause::kLowScore;
      else if (!r.in_map) c = MissCause::kNotInMap;
      else c = MissCause::kBelowThreshold;
    }
    s.causes.push_back(c);
  }
  const double t16 = threshold * 65535.0;
  for (size_t f = 0; f < maps_.size(); ++f) {
    const cv::Mat& label = labels_[f];
    const cv::Mat predicted = (maps_[f] > t16) & (label > 0);
    cv::Mat components, stats, centroids;
    const int n = cv::connectedComponentsWithStats(predicted, components, stats, centroids, 8, CV_32S);
    if (n <= 1) continue;
    const cv::Mat obstacle = label >= 2;
    const cv::Mat halo = Grown(obstacle, options_.halo_px);
    const cv::Mat wall = Grown(label == 0, options_.wall_px);
    std::vector<int> on_gt(n, 0), near_obstacle(n, 0), near_wall(n, 0);
    for (int y = 0; y < label.rows; ++y) {
      const int* c = components.ptr<int>(y);
      const uint8_t* o = obstacle.ptr<uint8_t>(y);
      const uint8_t* h = halo.ptr<uint8_t>(y);
      const uint8_t* w = wall.ptr<uint8_t>(y);
      for (int x = 0; x < label.cols; ++x) {
        if (c[x] == 0) continue;
        on_gt[c[x]] += o[x] ? 1 : 0;
        near_obstacle[c[x]] |= (h[x] && !o[x]) ? 1 : 0;
        near_wall[c[x]] |= w[x] ? 1 : 0;
      }
    }
    for (int k = 1; k < n; ++k) {
      const int area = stats.at<int>(k, cv::CC_STAT_AREA);
      if (2 * on_gt[k] >= area) continue;  // a true instance (>= 50% on obstacles)
      BlobRecord b;
      b.frame = f;
      b.area_px = area;
      b.box = cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                       stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
      b.place = (on_gt[k] > 0 || near_obstacle[k]) ? BlobPlace::kHalo
                : near_wall[k]                     ? BlobPlace::kWall
                                                   : BlobPlace::kFloor;
      s.false_blobs.push_back(b);
    }
  }
  return s;
}

std::string DiagnosisSummary::FrameName(size_t frame) const {
  return frame < frame_names.size() ? frame_names[frame] : std::string();
}

nlohmann::json DiagnosisSummary::ToJson() const {
  nlohmann::json inst = nlohmann::json::array();
  for (size_t i = 0; i < instances.size(); ++i) {
    const InstanceRecord& r = instances[i];
    inst.push_back({{"frame", r.frame},
                    {"frame_name", FrameName(r.frame)},
                    {"area_px", r.area_px},
                    {"box", {r.box.x, r.box.y, r.box.width, r.box.height}},
                    {"fill", r.fill},
                    {"best_proposal_iou", r.best_proposal_iou},
                    {"best_possible_iou", r.best_possible_iou},
                    {"best_box_iou", r.best_box_iou},
                    {"best_box_score", r.best_box_score},
                    {"best_score", r.best_score},
                    {"good_box_has_geometry", r.good_box_has_geometry},
                    {"in_map", r.in_map},
                    {"map_median", r.map_median},
                    {"cause", MissCauseToString(causes[i])}});
    if (!r.type.empty()) inst.back()["type"] = r.type;
  }
  nlohmann::json blobs = nlohmann::json::array();
  for (const BlobRecord& b : false_blobs) {
    blobs.push_back({{"frame", b.frame},
                     {"frame_name", FrameName(b.frame)},
                     {"area_px", b.area_px},
                     {"box", {b.box.x, b.box.y, b.box.width, b.box.height}},
                     {"place", BlobPlaceToString(b.place)}});
  }
  return {{"threshold", threshold}, {"frames", frames}, {"instances", inst}, {"false_blobs", blobs}};
}

std::string DiagnosisSummary::Table() const {
  std::ostringstream out;
  out << std::fixed;
  out << "diagnosis at threshold " << std::setprecision(3) << threshold << " (" << frames << " frames, "
      << instances.size() << " GT instances)\n";
  // Misses by cause (rows) and size (columns).
  const std::array<MissCause, 6> order = {MissCause::kFound,    MissCause::kNoBoxFits, MissCause::kNoProposal,
                                          MissCause::kLowScore, MissCause::kNotInMap,  MissCause::kBelowThreshold};
  std::array<int, 4> per_bin{};
  for (const InstanceRecord& r : instances) ++per_bin[SizeBin(r.area_px)];
  out << std::left << std::setw(22) << "instances (label px)" << std::right;
  for (const char* n : kSizeBinNames) out << std::setw(9) << n;
  out << std::setw(9) << "all" << std::setw(8) << "fill" << std::setw(10) << "best IoU" << std::setw(8) << "score"
      << std::setw(8) << "median" << "\n";
  out << std::left << std::setw(22) << "  total" << std::right;
  for (int n : per_bin) out << std::setw(9) << n;
  out << std::setw(9) << instances.size() << "\n";
  for (MissCause c : order) {
    std::array<int, 4> bins{};
    int all = 0;
    double iou = 0, score = 0, median = 0, fill = 0;
    int scored = 0;
    for (size_t i = 0; i < instances.size(); ++i) {
      if (causes[i] != c) continue;
      ++bins[SizeBin(instances[i].area_px)];
      ++all;
      iou += instances[i].best_proposal_iou;
      fill += instances[i].fill;
      median += instances[i].map_median;
      if (instances[i].best_score >= 0) {
        score += instances[i].best_score;
        ++scored;
      }
    }
    out << std::left << std::setw(22) << ("  " + MissCauseToString(c)) << std::right;
    for (int n : bins) out << std::setw(9) << n;
    out << std::setw(9) << all << std::setprecision(2) << std::setw(8) << (all ? fill / all : 0) << std::setw(10)
        << (all ? iou / all : 0) << std::setw(8) << (scored ? score / scored : 0) << std::setw(8)
        << (all ? median / all : 0) << "\n";
  }
  out << "  (means per row; fill: area / bounding box; best IoU: best proposal's pixel IoU; score: best score\n"
         "   of the proposals with IoU >= 0.5; median: the map's median over the instance; no box fits: no box\n"
         "   at all reaches IoU 0.5 with the shape)\n";
  // Misses by type (rows) and cause (columns), when the instances have types.
  std::map<std::string, std::array<int, 6>> by_type;
  for (size_t i = 0; i < instances.size(); ++i) {
    if (instances[i].type.empty()) continue;
    const auto at = std::find(order.begin(), order.end(), causes[i]);
    ++by_type[instances[i].type][static_cast<size_t>(at - order.begin())];
  }
  if (!by_type.empty()) {
    out << std::left << std::setw(20) << "instances by type" << std::right;
    for (const char* c : {"found", "no box fits", "no proposal", "low score", "not in map", "below thr."}) {
      out << std::setw(13) << c;
    }
    out << "\n";
    for (const auto& [type, counts] : by_type) {
      out << std::left << std::setw(20) << ("  " + type) << std::right;
      for (int n : counts) out << std::setw(13) << n;
      out << "\n";
    }
  }
  // False blobs by place.
  out << std::left << std::setw(22) << "false blobs" << std::right << std::setw(9) << "count" << std::setw(9)
      << "/frame" << std::setw(12) << "median px" << std::setw(12) << "pixels" << "\n";
  for (BlobPlace p : {BlobPlace::kHalo, BlobPlace::kWall, BlobPlace::kFloor}) {
    std::vector<int> areas;
    long long pixels = 0;
    for (const BlobRecord& b : false_blobs) {
      if (b.place != p) continue;
      areas.push_back(b.area_px);
      pixels += b.area_px;
    }
    int median = 0;
    if (!areas.empty()) {
      std::nth_element(areas.begin(), areas.begin() + areas.size() / 2, areas.end());
      median = areas[areas.size() / 2];
    }
    out << std::left << std::setw(22) << ("  " + BlobPlaceToString(p)) << std::right << std::setw(9)
        << areas.size() << std::setprecision(2) << std::setw(9)
        << (frames ? static_cast<double>(areas.size()) / frames : 0) << std::setw(12) << median << std::setw(12)
        << pixels << "\n";
  }
  return out.str();
}

}  // namespace org::eval
