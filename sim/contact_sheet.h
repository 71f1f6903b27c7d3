#pragma once

// `org sim contact-sheet ROOT -o sheet.png`: a grid of thumbnails of a
// dataset, for looking at what was generated. Each cell shows a frame and,
// next to it, the same frame with its label drawn over it (floor tinted
// green, obstacles red with a yellow outline, unlabelled left as is), with
// the sequence's name and frame number written in the corner.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace org::sim {

struct ContactSheetOptions {
  std::string split;          // only this split ("" = all)
  int frames_per_sequence = 2;  // evenly spaced labelled frames per sequence
  int thumb_width = 320;      // px of one thumbnail (height keeps the aspect)
  int columns = 2;            // cells (image + overlay pairs) per row
  int max_sequences = 32;     // at most this many sequences

  bool Check(std::string* why) const;
};

// The frame with its label drawn over it (see above); label CV_8UC1, same size.
cv::Mat LabelOverlay(const cv::Mat& bgr, const cv::Mat& label);

cv::Mat MakeContactSheet(const std::filesystem::path& root, const ContactSheetOptions& options);

// Writes the sheet to `out` (PNG); logs what it drew. Returns 0.
int RunContactSheetImpl(const std::filesystem::path& root, const std::filesystem::path& out,
                        const ContactSheetOptions& options);

}  // namespace org::sim
