#pragma once

// Per-frame object-id images (an extension of formats.md s.2): which object
// each pixel's primary ray hit, for boundary ground truth (a wall and the
// furniture in front of it have different ids; the label image gives both 0).
//
//   ROOT/objects/<split>/<scene>/<scene>_<seq>_<frame>_objectIds.png
//   16-bit single-channel PNG of the image's size:
//     0      nothing hit (the ray left the scene)
//     1      the floor (whatever is reflected in it, its shadows and texture)
//     >= 2   one id per object (each wall, piece of furniture, part of a
//            person, obstacle instance, ...), the same in every frame of the
//            sequence.
// Written by `org sim dataset` beside every label it writes.

#include <filesystem>
#include <optional>

#include <opencv2/core.hpp>

#include "capture/dataset/sequence.h"

namespace org {

// Object-id values.
inline constexpr uint16_t kObjectIdNone = 0;
inline constexpr uint16_t kObjectIdFloor = 1;
inline constexpr uint16_t kObjectIdFirst = 2;

// ROOT/objects/<split>/<scene>/<scene>_<seq>_<frame>_objectIds.png, 16-bit single-channel PNG.
std::filesystem::path ObjectIdsPath(const SequencePaths& paths, int frame_number);

// CV_16UC1 of the frame's object ids; std::nullopt when the file is absent; throws org::FormatError
// naming the file when it is not a 16-bit single-channel PNG of `expected_size`.
std::optional<cv::Mat> ReadObjectIds(const SequencePaths& paths, int frame_number, cv::Size expected_size);

// Writes atomically (core/atomic_file.h). `ids` must be CV_16UC1 and not empty (org::Error otherwise).
void WriteObjectIds(const SequencePaths& paths, int frame_number, const cv::Mat& ids);

}  // namespace org
