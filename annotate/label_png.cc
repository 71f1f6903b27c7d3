#include "annotate/label_png.h"

#include <opencv2/imgcodecs.hpp>

namespace org::annotate {

std::optional<cv::Mat> DecodeLabelPng(std::string_view bytes, int width, int height, std::string* why) {
  const std::string expected =
      "expected an 8-bit single-channel PNG of " + std::to_string(width) + "x" + std::to_string(height);
  static constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 8 || bytes.substr(0, 8) != std::string_view(kSignature, 8)) {
    *why = expected + ", got " + std::to_string(bytes.size()) + " bytes without the PNG signature";
    return std::nullopt;
  }
  if (bytes.size() > size_t{1} << 30) {
    *why = expected + ", got " + std::to_string(bytes.size()) + " bytes (more than 1 GiB)";
    return std::nullopt;
  }
  cv::Mat label;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    label = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    *why = expected + ", got a PNG that does not decode: " + e.what();
    return std::nullopt;
  }
  if (label.empty()) {
    *why = expected + ", got a PNG that does not decode";
    return std::nullopt;
  }
  if (label.type() != CV_8UC1 || label.cols != width || label.rows != height) {
    *why = expected + ", got " + std::to_string(label.channels()) + " channel(s) of " +
           (label.depth() == CV_8U ? "8" : "16") + " bits, " + std::to_string(label.cols) + "x" +
           std::to_string(label.rows);
    return std::nullopt;
  }
  return label.isContinuous() ? label : label.clone();
}

}  // namespace org::annotate
