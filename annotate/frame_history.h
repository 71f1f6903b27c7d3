#pragma once

// `org annotate history`: the versions kept of one frame's label (or of a
// point-pair file) by the annotation server (save_history.h), and restoring
// one from the shell exactly as the page does: the version is checked (a
// label must be an 8-bit single-channel PNG of the frame's size), the
// current file is kept first, and the version is written back byte for
// byte, atomically.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "annotate/label_stats.h"
#include "annotate/save_history.h"

namespace org::annotate {

struct FrameHistoryOptions {
  std::filesystem::path root;   // dataset root (required)
  SequenceFilter filter;        // narrows --frame given as a number
  std::string frame;            // a frame name ("01_Hall_001_0000003") or number (3)
  std::filesystem::path pairs;  // instead of a frame: a ground_pairs.yaml the server wrote
  std::string restore;          // empty: list only; "1" newest, "2" ..., or a version id
  int max_versions = 50;        // as the server's --history

  bool Check(std::string* why) const;
};

struct FrameHistoryResult {
  std::string what;                    // the frame name, or the pairs file
  std::filesystem::path target;        // the label PNG (or pairs file) a restore writes
  std::vector<SavedVersion> versions;  // newest first, before any restore
  std::optional<SavedVersion> restored;
  std::optional<SavedVersion> kept;    // the current file, kept before the restore
};

// Throws org::UsageError for an unknown frame or version, org::Error for a
// version that is not a valid label of the frame.
FrameHistoryResult RunFrameHistory(const FrameHistoryOptions& options);

}  // namespace org::annotate
