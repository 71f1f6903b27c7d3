#include "capture/png_encoder.h"

#include <zlib.h>

#include <cstring>

#include "core/error.h"

namespace org {
namespace {

int ZlibStrategy(const std::string& name) {
  if (name == "rle") return Z_RLE;
  if (name == "default") return Z_DEFAULT_STRATEGY;
  if (name == "filtered") return Z_FILTERED;
  if (name == "huffman") return Z_HUFFMAN_ONLY;
  return -1;
}

void PutU32(std::vector<uint8_t>* out, size_t at, uint32_t v) {
  (*out)[at] = static_cast<uint8_t>(v >> 24);
  (*out)[at + 1] = static_cast<uint8_t>(v >> 16);
  (*out)[at + 2] = static_cast<uint8_t>(v >> 8);
  (*out)[at + 3] = static_cast<uint8_t>(v);
}

// Appends a chunk header (length placeholder + type); returns the offset of the length.
size_t BeginChunk(std::vector<uint8_t>* out, const char type[4]) {
  const size_t at = out->size();
  out->resize(at + 8);
  std::memcpy(out->data() + at + 4, type, 4);
  return at;
}

// Fills in the length and appends the CRC of type + data.
void EndChunk(std::vector<uint8_t>* out, size_t at) {
  const size_t length = out->size() - at - 8;
  PutU32(out, at, static_cast<uint32_t>(length));
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), out->data() + at + 4, static_cast<uInt>(length + 4));
  const size_t end = out->size();
  out->resize(end + 4);
  PutU32(out, end, static_cast<uint32_t>(crc));
}

// One row, filtered, channels in PNG order (RGB) into `dst` (filter byte first).
void FilterRow(const uint8_t* row, const uint8_t* above, int width, int channels, PngFilter filter, uint8_t* dst) {
  *dst++ = static_cast<uint8_t>(filter);
  const int n = width * channels;
  // PNG stores RGB; OpenCV holds BGR: channel c of PNG is channel map[c] of the row.
  const int map3[3] = {2, 1, 0}, map1[1] = {0};
  const int* map = channels == 3 ? map3 : map1;
  for (int x = 0; x < n; x += channels) {
    for (int c = 0; c < channels; ++c) {
      const uint8_t v = row[x + map[c]];
      uint8_t p = 0;
      if (filter == PngFilter::kSub && x > 0) p = row[x - channels + map[c]];
      if (filter == PngFilter::kUp && above) p = above[x + map[c]];
      dst[x + c] = static_cast<uint8_t>(v - p);
    }
  }
}

}  // namespace

bool PngEncoderOptions::Check(std::string* why) const {
  if (zlib_level < 0 || zlib_level > 9) {
    if (why) *why = "png zlib_level must be 0..9";
    return false;
  }
  if (ZlibStrategy(strategy) < 0) {
    if (why) *why = "png strategy must be rle, default, filtered or huffman, got '" + strategy + "'";
    return false;
  }
  if (filter != PngFilter::kNone && filter != PngFilter::kSub && filter != PngFilter::kUp) {
    if (why) *why = "png filter must be none, sub or up";
    return false;
  }
  return true;
}

std::string PngEncoderOptions::ToString() const {
  const char* f = filter == PngFilter::kSub ? "sub" : filter == PngFilter::kUp ? "up" : "none";
  return std::string("filter ") + f + ", zlib level " + std::to_string(zlib_level) + ", strategy " + strategy;
}

std::vector<uint8_t> EncodePng(const cv::Mat& image, const PngEncoderOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("EncodePng: " + why);
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1))
    throw Error("EncodePng: expected a non-empty 8-bit BGR or grey image, got type " + std::to_string(image.type()));
  const int width = image.cols, height = image.rows, channels = image.channels();
  const size_t row_bytes = static_cast<size_t>(width) * channels + 1;

  z_stream z{};
  if (deflateInit2(&z, options.zlib_level, Z_DEFLATED, 15, 8, ZlibStrategy(options.strategy)) != Z_OK)
    throw Error("EncodePng: deflateInit2 failed");
  const uLong bound = deflateBound(&z, static_cast<uLong>(row_bytes * height));

  std::vector<uint8_t> out{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};  // the signature
  out.reserve(8 + 25 + 12 + bound + 12);
  size_t at = BeginChunk(&out, "IHDR");
  out.resize(out.size() + 13);
  PutU32(&out, at + 8, static_cast<uint32_t>(width));
  PutU32(&out, at + 12, static_cast<uint32_t>(height));
  out[at + 16] = 8;                      // bit depth
  out[at + 17] = channels == 3 ? 2 : 0;  // colour type: RGB or grey
  out[at + 18] = out[at + 19] = out[at + 20] = 0;  // deflate, adaptive filtering (method 0), no interlace
  EndChunk(&out, at);

  at = BeginChunk(&out, "IDAT");
  const size_t data_start = out.size();
  out.resize(data_start + bound);
  z.next_out = out.data() + data_start;
  z.avail_out = static_cast<uInt>(bound);
  std::vector<uint8_t> row(row_bytes);
  int rc = Z_OK;
  for (int y = 0; y < height && rc == Z_OK; ++y) {
    FilterRow(image.ptr<uint8_t>(y), y > 0 ? image.ptr<uint8_t>(y - 1) : nullptr, width, channels, options.filter,
              row.data());
    z.next_in = row.data();
    z.avail_in = static_cast<uInt>(row_bytes);
    rc = deflate(&z, y + 1 == height ? Z_FINISH : Z_NO_FLUSH);
    if (rc == Z_STREAM_END && y + 1 == height) break;
    if (z.avail_in != 0) rc = Z_BUF_ERROR;  // the bound was too small: cannot happen
  }
  const uLong produced = z.total_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw Error("EncodePng: zlib deflate failed (" + std::to_string(rc) + ")");
  out.resize(data_start + produced);
  EndChunk(&out, at);
  at = BeginChunk(&out, "IEND");
  EndChunk(&out, at);
  return out;
}

}  // namespace org
