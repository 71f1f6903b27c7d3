#include "calib/aprilgrid_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::calib {

bool AprilgridDetectorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(quad_decimate >= 1.0)) return fail("quad_decimate must be >= 1");
  if (!(quad_sigma >= 0.0)) return fail("quad_sigma must be >= 0");
  if (max_hamming < 0 || max_hamming > 2) return fail("max_hamming must be in 0..2");
  if (!(border_margin_px >= 0)) return fail("border_margin_px must be >= 0");
  if (max_subpixel_half_window < 1) return fail("max_subpixel_half_window must be >= 1");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

namespace {

// tag36h11 with Kalibr's 2-bit border (see the header). Owns its arrays.
apriltag_family_t* CreateKalibrTag36h11() {
  apriltag_family_t* stock = tag36h11_create();
  auto* fam = static_cast<apriltag_family_t*>(std::calloc(1, sizeof(apriltag_family_t)));
  fam->ncodes = stock->ncodes;
  fam->codes = static_cast<uint64_t*>(std::malloc(sizeof(uint64_t) * stock->ncodes));
  std::memcpy(fam->codes, stock->codes, sizeof(uint64_t) * stock->ncodes);
  fam->nbits = stock->nbits;
  fam->bit_x = static_cast<uint32_t*>(std::malloc(sizeof(uint32_t) * stock->nbits));
  fam->bit_y = static_cast<uint32_t*>(std::malloc(sizeof(uint32_t) * stock->nbits));
  const int shift = kAprilgridBorderBits - 1;  // stock bits are inside a 1-bit border
  for (uint32_t i = 0; i < stock->nbits; ++i) {
    fam->bit_x[i] = stock->bit_x[i] + shift;
    fam->bit_y[i] = stock->bit_y[i] + shift;
  }
  fam->width_at_border = stock->width_at_border + 2 * shift;  // 10
  fam->total_width = fam->width_at_border + 2;                // white ring outside
  fam->reversed_border = stock->reversed_border;
  fam->h = stock->h;
  const char* name = "tag36h11-kalibr";
  fam->name = static_cast<char*>(std::malloc(std::strlen(name) + 1));
  std::strcpy(fam->name, name);
  fam->impl = nullptr;
  tag36h11_destroy(stock);
  return fam;
}

void DestroyFamily(apriltag_family_t* fam) {
  std::free(fam->codes);
  std::free(fam->bit_x);
  std::free(fam->bit_y);
  std::free(fam->name);
  std::free(fam);
}

}  // namespace

struct AprilgridDetector::Impl {
  CalibrationTarget target;
  AprilgridDetectorOptions options;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
};

AprilgridDetector::AprilgridDetector(const CalibrationTarget& target, const AprilgridDetectorOptions& options)
    : impl_(new Impl) {
  std::string why;
  if (!options.Check(&why)) {
    delete impl_;
    throw UsageError("aprilgrid detector options: " + why);
  }
  if (target.type != TargetType::kAprilgrid) {
    delete impl_;
    throw Error("AprilgridDetector needs an aprilgrid target, got " + target.Describe());
  }
  impl_->target = target;
  impl_->options = options;
  impl_->family = CreateKalibrTag36h11();
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, std::max(1, options.max_hamming));
  impl_->detector->quad_decimate = static_cast<float>(options.quad_decimate);
  impl_->detector->quad_sigma = static_cast<float>(options.quad_sigma);
  impl_->detector->nthreads = options.num_threads;
  impl_->detector->refine_edges = true;
  impl_->detector->decode_sharpening = 0.25;
}

AprilgridDetector::~AprilgridDetector() {
  apriltag_detector_destroy(impl_->detector);  // frees the family's decode table
  DestroyFamily(impl_->family);
  delete impl_;
}

namespace {

struct DetectedTag {
  int id;
  std::array<cv::Point2f, 4> corners;
  bool thinned;  // found on the thinned image (corners one pixel inside)
};

// libapriltag on `image`: accepted tags (Hamming, margin, grid ids, border);
// counts into `out`.
std::vector<DetectedTag> FindTags(apriltag_detector_t* detector, const cv::Mat& image, bool thinned,
                                  const CalibrationTarget& target, const AprilgridDetectorOptions& o,
                                  AprilgridDetection* out) {
  image_u8_t im{image.cols, image.rows, static_cast<int32_t>(image.step[0]), image.data};
  zarray_t* detections = apriltag_detector_detect(detector, &im);
  std::vector<DetectedTag> tags;
  const double margin = o.border_margin_px;
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det;
    zarray_get(detections, i, &det);
    if (det->hamming > o.max_hamming || det->decision_margin < o.min_decision_margin) continue;
    out->max_id_seen = std::max(out->max_id_seen, det->id);
    if (det->id < 0 || det->id >= target.NumTags()) {
      ++out->num_rejected_tags;
      ++out->num_out_of_grid;
      continue;
    }
    DetectedTag tag{det->id, {}, thinned};
    bool inside = true;
    for (int c = 0; c < 4; ++c) {
      const double x = det->p[c][0], y = det->p[c][1];
      if (x < margin || y < margin || x > image.cols - 1 - margin || y > image.rows - 1 - margin) inside = false;
      tag.corners[c] = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
    }
    if (!inside) {
      ++out->num_rejected_tags;
      continue;
    }
    tags.push_back(tag);
  }
  apriltag_detections_destroy(detections);
  return tags;
}

double MeanEdge(const std::array<cv::Point2f, 4>& q) {
  double edge = 0;
  for (int c = 0; c < 4; ++c) edge += cv::norm(q[c] - q[(c + 1) % 4]);
  return edge / 4;
}

// Corners that disagree with their neighbours: each corner is predicted by
// a homography (target plane -> image) fitted to the nearest other corners
// of the view; one farther than `tol` px from its prediction is refined
// again from the prediction and dropped if it still disagrees.
void CheckCornersAgainstNeighbours(const cv::Mat& gray, const std::vector<int>& half_windows, bool subpixel,
                                   TargetView* view) {
  const size_t n = view->corners.size();
  if (n < 8) return;
  std::vector<bool> keep(n, true);
  std::vector<CornerObservation> checked = view->corners;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& pi = view->corners[i].p_in_target;
    std::vector<std::pair<double, size_t>> near;
    for (size_t j = 0; j < n; ++j) {
      if (j != i) near.emplace_back((view->corners[j].p_in_target - pi).squaredNorm(), j);
    }
    const size_t k = std::min<size_t>(8, near.size());
    std::partial_sort(near.begin(), near.begin() + k, near.end());
    std::vector<cv::Point2f> src, dst;
    for (size_t m = 0; m < k; ++m) {
      const CornerObservation& c = view->corners[near[m].second];
      src.emplace_back(static_cast<float>(c.p_in_target.x()), static_cast<float>(c.p_in_target.y()));
      dst.emplace_back(static_cast<float>(c.pixel.x()), static_cast<float>(c.pixel.y()));
    }
    const cv::Mat h = cv::findHomography(src, dst, cv::RANSAC, 1.0);
    if (h.empty()) continue;
    std::vector<cv::Point2f> q{cv::Point2f(static_cast<float>(pi.x()), static_cast<float>(pi.y()))}, pred;
    cv::perspectiveTransform(q, pred, h);
    const int half = half_windows[i];
    const double tol = std::max(1.0, 0.25 * half);
    const Eigen::Vector2d p(pred[0].x, pred[0].y);
    if ((p - view->corners[i].pixel).norm() <= tol) continue;
    std::vector<cv::Point2f> again = pred;
    if (subpixel && half >= 2) {
      cv::cornerSubPix(gray, again, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
    }
    const Eigen::Vector2d r(again[0].x, again[0].y);
    if ((r - p).norm() <= tol) {
      checked[i].pixel = r;
    } else {
      keep[i] = false;
    }
  }
  view->corners.clear();
  for (size_t i = 0; i < n; ++i) {
    if (keep[i]) view->corners.push_back(checked[i]);
  }
}

}  // namespace

AprilgridDetection AprilgridDetector::Detect(const cv::Mat& image, const std::string& name) const {
  ORG_CHECK(!image.empty()) << "empty image " << name;
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  } else {
    gray = image;
  }
  ORG_CHECK(gray.type() == CV_8UC1) << "expected an 8-bit image: " << name;
  if (!gray.isContinuous()) gray = gray.clone();

  const CalibrationTarget& target = impl_->target;
  const AprilgridDetectorOptions& o = impl_->options;
  AprilgridDetection out;
  out.view.name = name;
  out.view.image_width = gray.cols;
  out.view.image_height = gray.rows;

  // Quads on the image itself and, when asked, on the thinned image; a tag
  // found in both keeps the unthinned quad (thinning erodes small tags).
  std::vector<DetectedTag> tags = FindTags(impl_->detector, gray, false, target, o, &out);
  if (o.separate_corner_squares) {
    cv::Mat thinned;
    cv::dilate(gray, thinned, cv::Mat::ones(3, 3, CV_8UC1));
    AprilgridDetection scratch;
    for (const DetectedTag& t : FindTags(impl_->detector, thinned, true, target, o, &scratch)) {
      const bool seen = std::any_of(tags.begin(), tags.end(), [&](const DetectedTag& u) { return u.id == t.id && !u.thinned; });
      if (!seen) tags.push_back(t);
    }
    out.max_id_seen = std::max(out.max_id_seen, scratch.max_id_seen);
  }
  std::map<int, int> id_count;
  for (const DetectedTag& t : tags) ++id_count[t.id];

  std::vector<int> half_windows;
  for (const DetectedTag& tag : tags) {
    if (id_count[tag.id] > 1) {
      ++out.num_rejected_tags;
      continue;
    }
    // The X junction is clean within the smaller of the gap g and the 2-bit
    // border: about 0.2 tag edges; stay well inside it.
    const int half = std::clamp(static_cast<int>(std::floor(0.12 * MeanEdge(tag.corners))), 1,
                                o.max_subpixel_half_window);
    std::array<cv::Point2f, 4> start = tag.corners;
    if (tag.thinned) {
      // The thinned black square is one pixel smaller on every side: move
      // each corner back out along the diagonal.
      const cv::Point2f centre = 0.25f * (start[0] + start[1] + start[2] + start[3]);
      for (cv::Point2f& p : start) {
        const cv::Point2f d = p - centre;
        const float n = std::sqrt(d.dot(d));
        if (n > 1e-3f) p += d * (static_cast<float>(std::sqrt(2.0)) / n);
      }
    }
    std::vector<cv::Point2f> refined(start.begin(), start.end());
    if (o.subpixel && half >= 2) {
      cv::cornerSubPix(gray, refined, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
    }
    ++out.num_tags;
    for (int c = 0; c < 4; ++c) {
      if (cv::norm(refined[c] - start[c]) > half) continue;  // refinement ran away
      CornerObservation obs;
      obs.id = target.PointIndex(tag.id, c);
      obs.p_in_target = target.points[obs.id];
      obs.pixel = Eigen::Vector2d(refined[c].x, refined[c].y);
      out.view.corners.push_back(obs);
      half_windows.push_back(half);
    }
  }
  if (o.check_neighbours) CheckCornersAgainstNeighbours(gray, half_windows, o.subpixel, &out.view);
  std::sort(out.view.corners.begin(), out.view.corners.end(),
            [](const CornerObservation& a, const CornerObservation& b) { return a.id < b.id; });
  return out;
}

}  // namespace org::calib
