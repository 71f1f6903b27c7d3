#pragma once

// Where calibration images come from, and which of them are worth keeping.
//
// Sources (ResolveImageSource):
//   - a folder of images (.png .jpg .jpeg .bmp .tif .tiff), sorted by name;
//   - a video file (anything cv::VideoCapture opens), every `video_stride`-th frame;
//   - an ORG-layout dataset root or one sequence's image folder
//     (capture/dataset/sequence.h), frames in capture order.
//
// Keeping views: a frame whose 64-pixel-wide thumbnail differs from the last
// kept frame's by less than `min_thumbnail_difference` grey levels (mean
// absolute difference) is skipped before detection; after detection, a
// view is skipped when a kept view saw at least 80 % of the same corners
// and they moved less than `min_corner_motion` (fraction of the image
// diagonal, RMS over the shared corners). Frames with fewer than
// `min_corners` corners are dropped and reported.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/corner_observations.h"

namespace org::calib {

enum class ImageSourceKind { kImageFolder, kVideo, kSequence };
std::string ImageSourceKindToString(ImageSourceKind kind);

struct ImageSource {
  ImageSourceKind kind = ImageSourceKind::kImageFolder;
  std::filesystem::path path;
  std::vector<std::filesystem::path> images;  // folder and sequence sources
  size_t num_frames = 0;                      // known or estimated (video)
};

// Throws org::Error naming the path when it is none of the above or holds no image.
ImageSource ResolveImageSource(const std::filesystem::path& path);

struct ViewSelectionOptions {
  // Video: use every n-th frame.
  int video_stride = 1;
  // Skip a frame whose thumbnail barely differs from the last kept one (grey levels).
  double min_thumbnail_difference = 1.0;
  // Skip a view whose corners moved less than this fraction of the image diagonal.
  double min_corner_motion = 0.01;
  // Drop frames with fewer corners.
  int min_corners = 12;
  // Stop after this many kept views (0 = no limit).
  int max_views = 0;
  bool Check(std::string* why) const;
};

// Reads the source's frames in order; `visit(name, image)` returns false to stop.
// Unreadable images throw org::Error naming the file.
void ForEachFrame(const ImageSource& source, const ViewSelectionOptions& options,
                  const std::function<bool(const std::string& name, const cv::Mat& image)>& visit);

// Decides which views to keep (see the header comment).
class ViewSelector {
 public:
  explicit ViewSelector(const ViewSelectionOptions& options) : options_(options) {}

  // True when the frame is too similar to the last kept one to be worth detecting.
  bool SkipBeforeDetection(const cv::Mat& image);
  // "" when kept, else why not ("too few corners (5 < 12)", "too similar to view 3").
  std::string Consider(const TargetView& view);
  const std::vector<TargetView>& kept() const { return kept_; }
  bool Full() const { return options_.max_views > 0 && static_cast<int>(kept_.size()) >= options_.max_views; }

 private:
  ViewSelectionOptions options_;
  cv::Mat last_thumbnail_;
  cv::Mat candidate_thumbnail_;
  std::vector<TargetView> kept_;
};

}  // namespace org::calib
