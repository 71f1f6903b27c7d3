#pragma once

// Training samples of one labelled frame, as the authors select them
// (reference_notes item 8; the paper's section 3.5.2):
//
//  1. the pool: proposals with more than 40% of their area labelled
//     (label >= 1, floor or obstacle);
//  2. each pool box's target is its IoU with the obstacle instance
//     (8-connected component of label >= 2) it overlaps most, by pixels:
//     |box & instance| / |box | instance|; targets below 0.01 become 0;
//  3. per instance: its 5 pool boxes of highest IoU, plus the instance's own
//     bounding box (target: the instance's area / the box's area);
//  4. 20 negatives: the 4 pool boxes of highest objectness with IoU < 0.01
//     with every instance (default), or, with
//     `negatives_high_objectness_random`, 4 drawn at random among those with
//     objectness > 0.2 (the authors' train.m); then 16 drawn at random from
//     the rest of the pool;
//  5. optionally, `negatives_off_floor` boxes drawn at random among the
//     proposals mostly on label 0 (walls, furniture, people: more than
//     `off_floor_min_fraction` of their area and not in the pool of step 1),
//     with target 0 — the detector scores such boxes too.
// All boxes and the label are at the same (working) resolution.
//
// The target (`target`): the authors' pixel IoU above, or, for shapes a box
// cannot fit (a stool, a mop or a cable fills a quarter of its box, so no box
// reaches pixel IoU 0.5 and an IoU-trained forest scores every box on it
// low), the box IoU with the instance's bounding box,
//   |box & bbox(I)| / |box | bbox(I)|,
// which is 1 for the instance's own box whatever its shape. Every step above
// then uses that IoU (pool ranking, negatives, own-box target).

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::detect {

// Which overlap the samples' targets are.
enum class SampleTarget { kPixelIoU, kBoxIoU };
std::string SampleTargetToString(SampleTarget t);              // "pixel-iou", "box-iou"
SampleTarget SampleTargetFromString(const std::string& name);  // throws UsageError

struct TrainingSampleOptions {
  // Box IoU by default: on a validation render (issue 15 note) it found
  // 53% of the obstacles at FPR 2% against 44% with the authors' pixel IoU,
  // with fewer false blobs.
  SampleTarget target = SampleTarget::kBoxIoU;
  double min_labelled_fraction = 0.4;  // pool: share of the box labelled >= 1
  int top_per_instance = 5;
  int negatives_high_objectness = 4;
  // true: the authors' draw; false (default): the top ones by objectness,
  // what every model and measurement of sessions 1-5 used (the authors'
  // draw has not been measured on validation yet).
  bool negatives_high_objectness_random = false;
  double negative_min_objectness = 0.2;          // the authors' draw: among boxes with objectness above this
  int negatives_random = 16;
  int negatives_off_floor = 0;         // boxes mostly on label 0 (0 = the authors': none)
  double off_floor_min_fraction = 0.5; // "mostly": share of the box on label 0
  double negative_max_iou = 0.01;      // "IoU < 0.01"
  double min_target = 0.01;            // targets below are set to 0
  bool Check(std::string* why) const;
};

struct TrainingSample {
  int proposal = -1;        // index into the proposals; -1 for an instance's own box
  cv::Rect box;
  float target = 0;         // IoU with the best-overlapping instance
  int instance = -1;        // that instance (0-based), -1 if none overlaps
};

struct ObstacleInstancesOfLabel {
  cv::Mat components;               // CV_32S, 0 = none, k + 1 = instance k
  std::vector<cv::Rect> boxes;
  std::vector<int> areas;
};
ObstacleInstancesOfLabel LabelInstances(const cv::Mat& label);

// IoU of a box with every instance: per pixel (integral images) or with the
// instance's bounding box (SampleTarget).
class InstanceOverlap {
 public:
  InstanceOverlap(const cv::Mat& label, const ObstacleInstancesOfLabel& instances,
                  SampleTarget target = SampleTarget::kPixelIoU);
  double LabelledFraction(const cv::Rect& box) const;  // share of the box with label >= 1
  double IoU(const cv::Rect& box, int instance) const;
  // Best instance and its IoU (-1, 0 when none overlaps).
  std::pair<int, double> Best(const cv::Rect& box) const;

 private:
  cv::Mat labelled_;                 // CV_32S integral
  std::vector<cv::Mat> instance_;    // CV_32S integrals
  std::vector<int> areas_;
  std::vector<cv::Rect> boxes_;
  SampleTarget target_;
};

std::vector<TrainingSample> SelectTrainingSamples(const std::vector<cv::Rect>& proposals,
                                                  const std::vector<float>& objectness, const cv::Mat& label,
                                                  const TrainingSampleOptions& options, std::mt19937_64& rng);

}  // namespace org::detect
