#include "annotate/frame_history.h"

#include <algorithm>

#include "annotate/label_png.h"
#include "annotate/root_paths.h"
#include "capture/dataset/png_info.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace org::annotate {
namespace fs = std::filesystem;
namespace {

struct FoundFrame {
  SequenceId id;
  Frame frame;
  fs::path label_path;
};

bool IsNumber(const std::string& s) {
  return !s.empty() && s.size() < 10 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

FoundFrame FindFrame(const FrameHistoryOptions& o) {
  std::vector<FoundFrame> found;
  for (const SequenceId& id : SelectSequences(o.root, o.filter)) {
    const Sequence seq = Sequence::Open(o.root, id);
    for (const Frame& f : seq.frames()) {
      if (f.name == o.frame || (IsNumber(o.frame) && f.number == std::stoi(o.frame))) {
        found.push_back(FoundFrame{id, f, seq.paths().LabelPath(f.number)});
      }
    }
  }
  if (found.empty()) {
    throw UsageError(o.root.string() + " has no frame '" + o.frame +
                     "' in the selected sequences (expected a frame name such as 01_Hall_001_0000003, or a number)");
  }
  if (found.size() > 1) {
    std::string names;
    for (const FoundFrame& f : found) names += (names.empty() ? "" : ", ") + f.id.ToString() + " " + f.frame.name;
    throw UsageError("frame " + o.frame + " is in " + std::to_string(found.size()) + " sequences (" + names +
                     "); choose one with --split, --scene and --seq, or give the frame name");
  }
  return found.front();
}

}  // namespace

bool FrameHistoryOptions::Check(std::string* why) const {
  if (root.empty()) {
    *why = "root: required (a dataset root, formats.md s.2)";
    return false;
  }
  if (frame.empty() == pairs.empty()) {
    *why = "expected one of --frame (a frame name or number) and --pairs (a ground_pairs.yaml)";
    return false;
  }
  if (max_versions < 1) {
    *why = "history: expected at least 1, got " + std::to_string(max_versions);
    return false;
  }
  return true;
}

FrameHistoryResult RunFrameHistory(const FrameHistoryOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw UsageError(why);
  const SaveHistory history(o.root, o.max_versions);
  FrameHistoryResult result;
  std::string key;
  int width = 0, height = 0;
  if (!o.frame.empty()) {
    const FoundFrame f = FindFrame(o);
    key = SaveHistory::FrameKey(f.id, f.frame.name);
    result.what = f.frame.name;
    result.target = f.label_path;
    const std::optional<PngInfo> info = ReadPngInfo(f.frame.image_path, &why);
    if (!info) throw Error(f.frame.image_path.string() + ": cannot read the PNG header: " + why);
    width = info->width;
    height = info->height;
  } else {
    key = SaveHistory::PairsKey(o.pairs);
    result.what = o.pairs.string();
    result.target = o.pairs;
  }
  result.versions = history.List(key);
  if (o.restore.empty()) return result;

  const SavedVersion version = history.Choose(key, o.restore);
  if (!IsInsideRoot(o.root, version.path, &why)) throw Error("history version refused: " + why);
  const std::string bytes = ReadTextFile(version.path);
  if (!o.frame.empty() && !DecodeLabelPng(bytes, width, height, &why)) {
    throw Error(version.path.string() + ": " + why);
  }
  result.kept = history.Keep(key, result.target);
  WriteFileAtomic(result.target, bytes);
  result.restored = version;
  return result;
}

}  // namespace org::annotate
