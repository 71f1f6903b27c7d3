#pragma once

// The check a label PNG passes before the annotation server shows it or
// restores it (formats.md s.2): a PNG (by its signature) whose header
// states exactly the frame's image size (checked before decoding, so a
// header claiming a huge image allocates nothing), decoding to 8 bits and
// one channel of that size. One function so that
// the server, `org annotate history` and the fuzzer check the same thing.

#include <optional>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace org::annotate {

// The decoded label, or nullopt with what was expected and what came in *why.
std::optional<cv::Mat> DecodeLabelPng(std::string_view bytes, int width, int height, std::string* why);

}  // namespace org::annotate
