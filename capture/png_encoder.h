#pragma once

// A fast PNG encoder for recording: one fixed row filter and zlib with a
// chosen level and strategy, instead of libpng's adaptive filtering (which
// tries all five filters on every row and costs about 3x the time of the
// whole rest of the encoding at zlib level 1).
//
// PNG (ISO/IEC 15948): signature, IHDR (width, height, bit depth 8, colour
// type 2 = RGB or 0 = grey), one or more IDAT chunks holding one zlib stream
// of the filtered rows, IEND; each chunk is length, type, data, CRC-32 of
// type + data. Each row is prefixed by its filter byte; with filter Sub a
// byte is stored as x - a (a: the same channel one pixel to the left, 0 at
// the row start), with Up as x - b (b: the byte above, 0 on the first row);
// arithmetic mod 256. The output decodes with any PNG reader (cv::imread).

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org {

enum class PngFilter { kNone = 0, kSub = 1, kUp = 2 };

struct PngEncoderOptions {
  // Row filter for every row (Sub: best for camera images of the ones that
  // cost nothing to choose).
  PngFilter filter = PngFilter::kSub;
  // zlib level 0..9 (1: fastest that compresses).
  int zlib_level = 1;
  // zlib strategy: "rle" (Z_RLE: fastest, and as small as level 1's default
  // on filtered camera data), "default", "filtered" or "huffman".
  std::string strategy = "rle";
  bool Check(std::string* why) const;
  // e.g. "filter sub, zlib level 1, strategy rle" (for manifests).
  std::string ToString() const;
};

// Encodes an 8-bit BGR (CV_8UC3) or grey (CV_8UC1) image. Throws org::Error
// for another type or when zlib fails.
std::vector<uint8_t> EncodePng(const cv::Mat& image, const PngEncoderOptions& options = {});

}  // namespace org
