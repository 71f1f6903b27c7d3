#pragma once

// The header of a PNG file (its IHDR chunk): size, channels and bit depth,
// read without decoding the pixels, so that checking thousands of 1920x1080
// images for their size costs one small read each.
//
// Channels follow the PNG colour type: 0 grey -> 1, 2 RGB -> 3,
// 3 palette -> 1 (an index; OpenCV decodes it to 3-channel colour),
// 4 grey+alpha -> 2, 6 RGBA -> 4.

#include <filesystem>
#include <optional>
#include <string>

namespace org {

struct PngInfo {
  int width = 0;
  int height = 0;
  int channels = 0;    // samples per pixel as stored (see above)
  int bit_depth = 0;   // bits per sample: 1, 2, 4, 8 or 16
  int color_type = 0;  // PNG colour type 0, 2, 3, 4 or 6
};

// Reads the header; nullopt (and the reason in *why) when the file cannot be
// opened or is not a PNG.
std::optional<PngInfo> ReadPngInfo(const std::filesystem::path& path, std::string* why = nullptr);

}  // namespace org
