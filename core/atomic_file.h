#pragma once

// Crash-safe file output: everything the suite writes goes to a temporary
// file in the destination folder, is flushed to disk, and is renamed over the
// destination. A reader sees either the old file or the new one, never a
// half-written one, and a failed write leaves the old file untouched.

#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace org {

// Writes `contents` to `path` atomically (temp file + fsync + rename).
// Creates missing parent folders. Throws org::Error naming the path on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// Encodes `image` by the extension of `path` (.png, .jpg, ...) and writes it
// atomically. `params` are cv::imencode parameters.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image,
                      const std::vector<int>& params = {});

// Reads a whole text file; throws org::Error naming the path if unreadable.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace org
