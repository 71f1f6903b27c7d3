#include "annotate/save_history.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "annotate/root_paths.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace org::annotate {
namespace fs = std::filesystem;
namespace {

// "20261220T114501.123456Z" for now (UTC).
std::string TimeStamp() {
  const auto now = std::chrono::system_clock::now();
  const auto micros = std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(micros / 1000000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%04d%02d%02dT%02d%02d%02d.%06dZ", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday,
                utc.tm_hour, utc.tm_min, utc.tm_sec, static_cast<int>(micros % 1000000));
  return buf;
}

}  // namespace

bool IsVersionId(const std::string& id) {
  if (id.empty() || id.size() > 64 || id.front() == '.' || id.front() == '-') return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= '0' && c <= '9') || c == 'T' || c == 'Z' || c == '.' || c == '-';
  });
}

SaveHistory::SaveHistory(fs::path root, int max_versions) : root_(std::move(root)), max_versions_(max_versions) {
  if (max_versions_ < 1) throw UsageError("history: expected at least 1 version kept, got " + std::to_string(max_versions));
}

std::string SaveHistory::FrameKey(const SequenceId& id, const std::string& frame_name) {
  return id.split + "/" + frame_name;
}

std::string SaveHistory::PairsKey(const fs::path& output) { return "ground_pairs/" + output.filename().string(); }

fs::path SaveHistory::Folder(const std::string& key) const { return root_ / ".org-annotate" / "history" / key; }

std::optional<SavedVersion> SaveHistory::Keep(const std::string& key, const fs::path& file) const {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  const fs::path folder = Folder(key);
  std::string why;
  if (!IsInsideRoot(root_, folder, &why)) throw Error("history folder refused: " + why);
  const std::string contents = ReadTextFile(file);
  const std::string ext = file.extension().string();
  const std::string stamp = TimeStamp();
  std::string id = stamp;
  for (int n = 2; fs::exists(folder / (id + ext), ec); ++n) id = stamp + "-" + std::to_string(n);
  SavedVersion version{id, folder / (id + ext), contents.size()};
  WriteFileAtomic(version.path, contents);
  const std::vector<SavedVersion> all = List(key);
  for (size_t i = static_cast<size_t>(max_versions_); i < all.size(); ++i) fs::remove(all[i].path, ec);
  return version;
}

std::vector<SavedVersion> SaveHistory::List(const std::string& key) const {
  std::vector<SavedVersion> versions;
  std::error_code ec;
  const fs::path folder = Folder(key);
  if (!fs::is_directory(folder, ec)) return versions;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string id = e.path().stem().string();
    if (!IsVersionId(id) || e.path().filename().string().find(".tmp") != std::string::npos) continue;
    versions.push_back(SavedVersion{id, e.path(), e.file_size(ec)});
  }
  // Newest first (the ids sort by time; "...Z-2" sorts after "...Z" of the same time).
  std::sort(versions.begin(), versions.end(),
            [](const SavedVersion& a, const SavedVersion& b) { return a.id > b.id; });
  return versions;
}

std::optional<SavedVersion> SaveHistory::Find(const std::string& key, const std::string& id) const {
  if (!IsVersionId(id)) return std::nullopt;
  for (const SavedVersion& v : List(key)) {
    if (v.id == id) return v;
  }
  return std::nullopt;
}

SavedVersion SaveHistory::Choose(const std::string& key, const std::string& which) const {
  const std::vector<SavedVersion> all = List(key);
  if (all.empty()) throw UsageError(key + " has no saved versions (" + Folder(key).string() + " is empty)");
  const bool is_position = !which.empty() && which.size() < 6 &&
                           std::all_of(which.begin(), which.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (is_position) {
    const size_t k = std::stoul(which);
    if (k >= 1 && k <= all.size()) return all[k - 1];
  } else if (const std::optional<SavedVersion> v = Find(key, which)) {
    return *v;
  }
  throw UsageError("no version '" + which + "' of " + key + ": expected 1.." + std::to_string(all.size()) +
                   " (1 is the newest) or an id such as " + all.front().id);
}

}  // namespace org::annotate
