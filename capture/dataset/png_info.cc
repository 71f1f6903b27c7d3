#include "capture/dataset/png_info.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>

namespace org {
namespace {

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

bool Fail(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

}  // namespace

std::optional<PngInfo> ReadPngInfo(const std::filesystem::path& path, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Fail(why, "cannot open");
    return std::nullopt;
  }
  // 8-byte signature, then the IHDR chunk: length (4), "IHDR" (4), width (4),
  // height (4), bit depth (1), colour type (1), ...
  std::array<unsigned char, 26> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  if (in.gcount() != static_cast<std::streamsize>(head.size())) {
    Fail(why, "file too short for a PNG header");
    return std::nullopt;
  }
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(head.data(), kSignature, 8) != 0) {
    Fail(why, "not a PNG file (bad signature)");
    return std::nullopt;
  }
  if (std::memcmp(head.data() + 12, "IHDR", 4) != 0) {
    Fail(why, "PNG file without an IHDR chunk");
    return std::nullopt;
  }
  PngInfo info;
  info.width = static_cast<int>(BigEndian32(head.data() + 16));
  info.height = static_cast<int>(BigEndian32(head.data() + 20));
  info.bit_depth = head[24];
  info.color_type = head[25];
  switch (info.color_type) {
    case 0: info.channels = 1; break;
    case 2: info.channels = 3; break;
    case 3: info.channels = 1; break;
    case 4: info.channels = 2; break;
    case 6: info.channels = 4; break;
    default:
      Fail(why, "unknown PNG colour type " + std::to_string(info.color_type));
      return std::nullopt;
  }
  if (info.width <= 0 || info.height <= 0) {
    Fail(why, "PNG header with zero size");
    return std::nullopt;
  }
  return info;
}

}  // namespace org
