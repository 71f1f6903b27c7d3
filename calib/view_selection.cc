#include "calib/view_selection.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "capture/dataset/sequence.h"
#include "core/error.h"

namespace org::calib {

namespace fs = std::filesystem;

std::string ImageSourceKindToString(ImageSourceKind kind) {
  switch (kind) {
    case ImageSourceKind::kImageFolder: return "image folder";
    case ImageSourceKind::kVideo: return "video";
    case ImageSourceKind::kSequence: return "ORG sequence";
  }
  return "unknown";
}

namespace {

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

}  // namespace

ImageSource ResolveImageSource(const fs::path& path) {
  ImageSource source;
  source.path = path;
  if (!fs::exists(path)) throw Error(path.string() + ": no such file or folder (expected images, a video or an ORG sequence)");
  if (fs::is_directory(path)) {
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file() && IsImageFile(entry.path())) source.images.push_back(entry.path());
    }
    if (!source.images.empty()) {
      std::sort(source.images.begin(), source.images.end());
      source.kind = ImageSourceKind::kImageFolder;
      source.num_frames = source.images.size();
      return source;
    }
    // No image in the folder itself: an ORG dataset root or sequence folder?
    DatasetSelection sel;
    try {
      sel = ResolveDatasetPath(path);
    } catch (const Error& e) {
      throw Error(path.string() + ": folder holds no image (.png .jpg .jpeg .bmp .tif) and is no ORG dataset (" +
                  e.what() + ")");
    }
    for (const SequenceId& id : sel.sequences) {
      const Sequence seq = Sequence::Open(sel.root, id);
      for (const Frame& f : seq.frames()) source.images.push_back(f.image_path);
    }
    if (source.images.empty()) throw Error(path.string() + ": the ORG dataset holds no image");
    source.kind = ImageSourceKind::kSequence;
    source.num_frames = source.images.size();
    return source;
  }
  cv::VideoCapture cap(path.string());
  if (!cap.isOpened()) throw Error(path.string() + ": cannot open as a video (and it is not a folder)");
  source.kind = ImageSourceKind::kVideo;
  const double n = cap.get(cv::CAP_PROP_FRAME_COUNT);
  source.num_frames = n > 0 ? static_cast<size_t>(n) : 0;
  return source;
}

bool ViewSelectionOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (video_stride < 1) return fail("video_stride must be >= 1");
  if (!(min_thumbnail_difference >= 0)) return fail("min_thumbnail_difference must be >= 0");
  if (!(min_corner_motion >= 0)) return fail("min_corner_motion must be >= 0");
  if (min_corners < 4) return fail("min_corners must be >= 4");
  if (max_views < 0) return fail("max_views must be >= 0");
  return true;
}

void ForEachFrame(const ImageSource& source, const ViewSelectionOptions& options,
                  const std::function<bool(const std::string&, const cv::Mat&)>& visit) {
  if (source.kind != ImageSourceKind::kVideo) {
    for (const fs::path& p : source.images) {
      const cv::Mat image = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
      if (image.empty()) throw Error(p.string() + ": cannot read the image");
      if (!visit(p.filename().string(), image)) return;
    }
    return;
  }
  cv::VideoCapture cap(source.path.string());
  if (!cap.isOpened()) throw Error(source.path.string() + ": cannot open the video");
  cv::Mat frame, gray;
  for (size_t index = 0; cap.read(frame); ++index) {
    if (index % options.video_stride != 0) continue;
    cv::cvtColor(frame, gray, frame.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    if (!visit("frame " + std::to_string(index), gray)) return;
  }
}

bool ViewSelector::SkipBeforeDetection(const cv::Mat& image) {
  const int w = 64, h = std::max(1, static_cast<int>(std::lround(64.0 * image.rows / image.cols)));
  cv::resize(image, candidate_thumbnail_, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  if (last_thumbnail_.empty() || last_thumbnail_.size() != candidate_thumbnail_.size()) return false;
  cv::Mat diff;
  cv::absdiff(candidate_thumbnail_, last_thumbnail_, diff);
  return cv::mean(diff)[0] < options_.min_thumbnail_difference;
}

std::string ViewSelector::Consider(const TargetView& view) {
  if (static_cast<int>(view.corners.size()) < options_.min_corners) {
    return "too few corners (" + std::to_string(view.corners.size()) + " < " + std::to_string(options_.min_corners) +
           ")";
  }
  const double diagonal = std::hypot(view.image_width, view.image_height);
  std::map<int, Eigen::Vector2d> mine;
  for (const CornerObservation& c : view.corners) mine[c.id] = c.pixel;
  for (size_t k = 0; k < kept_.size(); ++k) {
    int shared = 0;
    double sum = 0;
    for (const CornerObservation& c : kept_[k].corners) {
      const auto it = mine.find(c.id);
      if (it == mine.end()) continue;
      ++shared;
      sum += (it->second - c.pixel).squaredNorm();
    }
    const size_t larger = std::max(view.corners.size(), kept_[k].corners.size());
    if (shared < 0.8 * larger) continue;
    if (std::sqrt(sum / shared) < options_.min_corner_motion * diagonal) {
      return "too similar to kept view " + kept_[k].name;
    }
  }
  kept_.push_back(view);
  if (!candidate_thumbnail_.empty()) last_thumbnail_ = candidate_thumbnail_.clone();
  return "";
}

}  // namespace org::calib
