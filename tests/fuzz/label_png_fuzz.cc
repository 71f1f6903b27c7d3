// libFuzzer target: the label PNG check (annotate/label_png.h) and the PNG
// header reader (capture/dataset/png_info.h). The first input byte picks
// the expected size (1..16 x 1..16; 0xff: the size the PNG's header says,
// up to 1 Mpixel, as for the simulator's labels); an accepted label has
// exactly it.
#include <opencv2/core/utils/logger.hpp>

#include "annotate/label_png.h"
#include "capture/dataset/png_info.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = [] {
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    return true;
  }();
  (void)quiet;
  if (size < 1) return 0;
  const auto path = org::fuzz::ScratchFile(data + 1, size - 1, "label.png");
  std::string why;
  const auto info = org::ReadPngInfo(path, &why);
  if (info) org::fuzz::Require(info->width > 0 && info->height > 0 && info->channels >= 1 && info->channels <= 4);
  int width = 1 + (data[0] & 15), height = 1 + (data[0] >> 4);
  if (data[0] == 0xff && info && int64_t{info->width} * info->height <= (1 << 20)) {
    width = info->width;
    height = info->height;
  }
  const std::string bytes = org::fuzz::Text(data + 1, size - 1);
  const auto label = org::annotate::DecodeLabelPng(bytes, width, height, &why);
  if (label) {
    org::fuzz::Require(label->type() == CV_8UC1 && label->cols == width && label->rows == height);
  } else {
    org::fuzz::Require(!why.empty());
  }
  return 0;
}
