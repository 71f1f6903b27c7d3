#include "capture/dataset/object_ids.h"

#include <string>

#include <opencv2/imgcodecs.hpp>

#include "capture/dataset/png_info.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace org {
namespace fs = std::filesystem;

namespace {
constexpr const char* kObjectIdsSuffix = "_objectIds.png";

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }
}  // namespace

fs::path ObjectIdsPath(const SequencePaths& paths, int frame_number) {
  const SequenceId& id = paths.id;
  return paths.root / "objects" / id.split / id.scene / (FrameName(id.scene, id.seq, frame_number) + kObjectIdsSuffix);
}

std::optional<cv::Mat> ReadObjectIds(const SequencePaths& paths, int frame_number, cv::Size expected_size) {
  const fs::path path = ObjectIdsPath(paths, frame_number);
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  const std::string file = path.string();
  // The header first: OpenCV would quietly convert an 8-bit or colour PNG.
  std::string why;
  const std::optional<PngInfo> info = ReadPngInfo(path, &why);
  if (!info) throw FormatError(file, 0, "not a PNG (" + why + "); expected a 16-bit single-channel object-id PNG");
  if (info->color_type != 0 || info->bit_depth != 16) {
    throw FormatError(file, 0, "expected a 16-bit single-channel (grey) object-id PNG, got " +
                                   std::to_string(info->channels) + " channel(s) of " + std::to_string(info->bit_depth) +
                                   " bits");
  }
  if (info->width != expected_size.width || info->height != expected_size.height) {
    throw FormatError(file, 0, "object-id image is " + SizeText(info->width, info->height) + " but expected " +
                                   SizeText(expected_size.width, expected_size.height) + " (the frame's image size)");
  }
  cv::Mat ids = cv::imread(file, cv::IMREAD_UNCHANGED);
  if (ids.empty() || ids.type() != CV_16UC1 || ids.size() != expected_size) {
    throw FormatError(file, 0, "cannot decode the 16-bit object-id PNG (truncated or corrupt?)");
  }
  return ids;
}

void WriteObjectIds(const SequencePaths& paths, int frame_number, const cv::Mat& ids) {
  const fs::path path = ObjectIdsPath(paths, frame_number);
  ORG_CHECK(!ids.empty() && ids.type() == CV_16UC1)
      << "object ids for " << path.string() << " must be a non-empty CV_16UC1 image, got type " << ids.type();
  ORG_CHECK(frame_number >= 1) << "frame numbers count from 1, got " << frame_number;
  WriteImageAtomic(path, ids);
}

}  // namespace org
