#pragma once

// All-or-nothing output for importers: sequences are written under a hidden
// folder of the destination root (ROOT/.org-import-<pid>/, same file system,
// so moving is a rename) and moved into place together by Commit(). Until
// then the root is untouched; if the importer fails, the destructor removes
// the folder (and the root itself when it was created for the import and is
// still empty). Dataset readers list only image/<split>/..., so they never
// see a staging folder, not even one left behind by a killed import.

#include <filesystem>
#include <vector>

#include "capture/dataset/sequence.h"

namespace org {

class StagedRoot {
 public:
  // Creates `root` when missing and the staging folder in it.
  explicit StagedRoot(const std::filesystem::path& root);
  ~StagedRoot();
  StagedRoot(const StagedRoot&) = delete;
  StagedRoot& operator=(const StagedRoot&) = delete;

  const std::filesystem::path& root() const { return root_; }
  // Where to write: a dataset root of its own.
  const std::filesystem::path& staging() const { return staging_; }

  // Moves each sequence's image folder, odometry, timestamp and wheel files
  // and capture/ manifest from staging() into root(), after checking that
  // none of them exists there (org::Error naming it if one does, nothing
  // moved). Removes the staging folder.
  void Commit(const std::vector<SequenceId>& ids);

 private:
  std::filesystem::path root_;
  std::filesystem::path staging_;
  bool created_root_ = false;
  bool committed_ = false;
};

}  // namespace org
