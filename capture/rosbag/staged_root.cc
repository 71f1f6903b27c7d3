#include "capture/rosbag/staged_root.h"

#include <unistd.h>

#include <string>
#include <utility>

#include "capture/dataset/wheel_angles.h"
#include "capture/sequence_recorder.h"
#include "core/error.h"
#include "core/logging.h"

namespace fs = std::filesystem;

namespace org {
namespace {

// The files and folders of one sequence, as (path under staging, path under root).
std::vector<std::pair<fs::path, fs::path>> SequenceEntries(const fs::path& staging, const fs::path& root,
                                                           const SequenceId& id) {
  const SequencePaths from{staging, id}, to{root, id};
  return {{from.ImageDir(), to.ImageDir()},
          {from.OdometryPath(), to.OdometryPath()},
          {from.TimestampPath(), to.TimestampPath()},
          {WheelAnglesPath(from), WheelAnglesPath(to)},
          {ManifestPath(from), ManifestPath(to)}};
}

}  // namespace

StagedRoot::StagedRoot(const fs::path& root) : root_(root) {
  std::error_code ec;
  if (!fs::exists(root_, ec)) {
    fs::create_directories(root_, ec);
    if (ec) throw Error("cannot create the dataset root " + root_.string() + ": " + ec.message());
    created_root_ = true;
  } else if (!fs::is_directory(root_, ec)) {
    throw Error(root_.string() + " is not a folder (expected a dataset root)");
  }
  staging_ = root_ / (".org-import-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw Error("cannot create the staging folder " + staging_.string() + ": " + ec.message());
}

StagedRoot::~StagedRoot() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (ec) Log().warn("could not remove the staging folder {}: {}", staging_.string(), ec.message());
  if (!committed_ && created_root_ && fs::is_empty(root_, ec)) fs::remove(root_, ec);
}

void StagedRoot::Commit(const std::vector<SequenceId>& ids) {
  ORG_CHECK(!committed_) << "StagedRoot committed twice";
  std::error_code ec;
  std::vector<std::pair<fs::path, fs::path>> moves;
  for (const SequenceId& id : ids) {
    for (auto& [from, to] : SequenceEntries(staging_, root_, id)) {
      if (!fs::exists(from, ec)) continue;
      const bool empty_folder = fs::is_directory(to, ec) && fs::is_empty(to, ec);
      if (fs::exists(to, ec) && !empty_folder) {
        throw Error(to.string() + " appeared while importing (another writer?); nothing was moved into " +
                    root_.string());
      }
      moves.emplace_back(from, to);
    }
  }
  for (const auto& [from, to] : moves) {
    fs::create_directories(to.parent_path(), ec);
    if (fs::is_directory(to, ec)) fs::remove(to, ec);  // an empty folder, checked above
    fs::rename(from, to, ec);
    if (ec) throw Error("cannot move " + from.string() + " to " + to.string() + ": " + ec.message());
  }
  committed_ = true;
}

}  // namespace org
