#include "annotate/label_png.h"

#include <cstdint>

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
  // The size in the IHDR chunk first: a header claiming another (maybe huge)
  // size is refused before anything is decoded or allocated.
  if (bytes.size() < 24 || bytes.substr(12, 4) != "IHDR") {
    *why = expected + ", got a PNG without an IHDR chunk first";
    return std::nullopt;
  }
  auto be32 = [&bytes](size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  const uint32_t header_width = be32(16), header_height = be32(20);
  if (header_width != static_cast<uint32_t>(width) || header_height != static_cast<uint32_t>(height)) {
    *why = expected + ", got a PNG of " + std::to_string(header_width) + "x" + std::to_string(header_height);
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
