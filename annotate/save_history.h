#pragma once

// Earlier versions of the files the annotation tools overwrite, so that no
// save loses work: before a label PNG (or ground_pairs.yaml) is replaced,
// the file on disk is copied to
//
//   ROOT/.org-annotate/history/<key>/<UTC time>.<ext>
//   e.g. .../history/train/01_Hall_001_0000003/20261220T114501.123456Z.png
//
// byte for byte, and the oldest copies beyond `max_versions` per key are
// removed. A version is named by its id (the file stem, which sorts by
// time); listings are newest first, and restoring a version first keeps the
// current file like any other save, so a restore can itself be undone.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "capture/dataset/sequence.h"

namespace org::annotate {

struct SavedVersion {
  std::string id;               // "20261220T114501.123456Z" (maybe with "-2" when two share a time)
  std::filesystem::path path;   // the copy
  uintmax_t bytes = 0;
};

class SaveHistory {
 public:
  // max_versions >= 1: copies kept per key.
  SaveHistory(std::filesystem::path root, int max_versions = 50);

  // The key of a frame's label: "<split>/<frame name>".
  static std::string FrameKey(const SequenceId& id, const std::string& frame_name);
  // The key of a point-pair file: "ground_pairs/<file name>".
  static std::string PairsKey(const std::filesystem::path& output);
  // ROOT/.org-annotate/history/<key>.
  std::filesystem::path Folder(const std::string& key) const;

  // Copies `file` into the key's history if it exists (nullopt if it does
  // not) and drops the oldest copies beyond max_versions. Throws org::Error
  // naming the path when the copy cannot be written or would leave ROOT
  // (a linked history folder).
  std::optional<SavedVersion> Keep(const std::string& key, const std::filesystem::path& file) const;
  // The key's versions, newest first (empty if none).
  std::vector<SavedVersion> List(const std::string& key) const;
  // Version `id` of the key, or nullopt if there is none (ids are checked:
  // only the characters of a time stamp, so an id never names another path).
  std::optional<SavedVersion> Find(const std::string& key, const std::string& id) const;
  // The version chosen on the command line: "1" is the newest, "2" the one
  // before...; anything else is taken as an id. Throws org::UsageError
  // listing what there is when it names nothing.
  SavedVersion Choose(const std::string& key, const std::string& which) const;

  int max_versions() const { return max_versions_; }

 private:
  std::filesystem::path root_;
  int max_versions_;
};

// True if `id` could be a version id (digits, 'T', 'Z', '.', '-').
bool IsVersionId(const std::string& id);

}  // namespace org::annotate
