#include "capture/dataset/dataset_check.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "capture/dataset/png_info.h"
#include "capture/dataset/wheel_angles.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"

namespace org {
namespace fs = std::filesystem;
namespace {

constexpr const char* kImageSuffix = "_image.png";
constexpr const char* kLabelSuffix = "_gtCoarse_labelIds.png";

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string SizeText(const cv::Size& s) {
  return s.area() > 0 ? std::to_string(s.width) + "x" + std::to_string(s.height) : "-";
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// Left-aligned first `text_cols` columns, right-aligned numbers after them.
std::string FormatTable(const std::vector<std::vector<std::string>>& rows, size_t text_cols) {
  std::vector<size_t> width;
  for (const auto& row : rows) {
    width.resize(std::max(width.size(), row.size()), 0);
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::ostringstream out;
  for (const auto& row : rows) {
    std::string line;
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      line += c < text_cols ? row[c] + pad : pad + row[c];
      if (c + 1 < row.size()) line += "  ";
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << "\n";
  }
  return out.str();
}

std::string CountText(size_t n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

// ------------------------------------------------------------------ check

class Checker {
 public:
  Checker(const DatasetCheckOptions& options, DatasetCheckReport* report) : options_(options), report_(report) {}

  void CheckRoot(const fs::path& given) {
    DatasetSelection selection;
    try {
      selection = ResolveDatasetPath(given, options_.split);
    } catch (const std::exception& e) {
      report_->problems.push_back(e.what());
      return;
    }
    const fs::path canonical = fs::weakly_canonical(selection.root);
    if (!calibration_sizes_.count(canonical)) {
      ++report_->roots;
      calibration_sizes_[canonical] = CheckCalibration(selection.root / "calibration.yaml");
    }
    const std::optional<cv::Size> size = calibration_sizes_[canonical];
    if (selection.sequences.empty()) {
      Problem(selection.root / "image", "no sequences found" +
                                            (options_.split.empty() ? std::string() : " in split '" + options_.split + "'"));
    }
    for (const SequenceId& id : selection.sequences) CheckSequence(SequencePaths{selection.root, id}, size);
  }

 private:
  void Problem(const fs::path& file, const std::string& what) { report_->problems.push_back(file.string() + ": " + what); }
  void ProblemAt(const fs::path& file, int line, const std::string& what) {
    report_->problems.push_back(file.string() + ":" + std::to_string(line) + ": " + what);
  }

  std::optional<cv::Size> CheckCalibration(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      if (options_.require_calibration) {
        Problem(path, "missing (every dataset root needs its rig's calibration.yaml, formats.md s.3)");
      }
      return std::nullopt;
    }
    ++report_->text_files;
    try {
      const CalibrationBundle bundle = CalibrationBundle::Read(path);
      return cv::Size(bundle.camera.width, bundle.camera.height);
    } catch (const std::exception& e) {
      report_->problems.push_back(e.what());
      return std::nullopt;
    }
  }

  void CheckSequence(const SequencePaths& paths, const std::optional<cv::Size>& calibration_size) {
    ++report_->sequences;
    const SequenceId& id = paths.id;
    std::map<int, fs::path> images = ListImages(paths);

    // Odometry rows: one per image, same names, increasing frame numbers.
    CheckRows(paths, RowFile::kOdometry, true, images);
    CheckRows(paths, RowFile::kTimestamps, options_.require_timestamps, images);
    CheckRows(paths, RowFile::kWheelAngles, false, images);  // optional

    // Images.
    std::map<int, cv::Size> sizes;
    {
      Progress progress("checking " + id.ToString(), images.size(), options_.progress);
      std::optional<cv::Size> expected = calibration_size;
      for (const auto& [number, path] : images) {
        ++report_->images;
        const std::optional<cv::Size> s = CheckImage(path, expected);
        if (s) {
          sizes[number] = *s;
          if (!expected) expected = *s;  // without calibration: all like the first
        }
        progress.Add();
      }
    }
    CheckLabels(paths, images, sizes);
  }

  std::map<int, fs::path> ListImages(const SequencePaths& paths) {
    std::map<int, fs::path> images;
    for (const auto& entry : fs::directory_iterator(paths.ImageDir())) {
      const std::string name = entry.path().filename().string();
      if (entry.is_directory()) {
        Problem(entry.path(), "unexpected folder in a sequence image folder");
        continue;
      }
      if (!name.empty() && name[0] == '.') {
        Problem(entry.path(), "leftover temporary or hidden file (an interrupted write?)");
        continue;
      }
      std::optional<int> n;
      if (EndsWith(name, kImageSuffix)) {
        n = ParseFrameName(name.substr(0, name.size() - std::string(kImageSuffix).size()), paths.id.scene, paths.id.seq);
      }
      if (!n) {
        Problem(entry.path(), "unexpected file name (expected " + paths.id.scene + "_" + paths.id.seq +
                                  "_<7-digit frame>_image.png)");
        continue;
      }
      images[*n] = entry.path();
    }
    if (images.empty()) Problem(paths.ImageDir(), "no images");
    return images;
  }

  enum class RowFile { kOdometry, kTimestamps, kWheelAngles };

  // Checks a sequence's odometry, timestamp or wheel-angle file (one row per
  // image) against its images.
  void CheckRows(const SequencePaths& paths, RowFile which, bool required, const std::map<int, fs::path>& images) {
    std::error_code ec;
    const fs::path file = which == RowFile::kOdometry     ? paths.OdometryPath()
                          : which == RowFile::kTimestamps ? paths.TimestampPath()
                                                          : WheelAnglesPath(paths);
    const std::string kind = which == RowFile::kOdometry     ? "odometry"
                             : which == RowFile::kTimestamps ? "timestamp"
                                                             : "wheel-angle";
    if (!fs::exists(file, ec)) {
      if (required) Problem(file, "missing " + kind + " file (one row per image)");
      return;
    }
    ++report_->text_files;
    std::vector<std::string> row_problems;
    std::vector<int> lines;
    std::vector<std::string> names;
    try {
      if (which == RowFile::kOdometry) {
        for (const auto& r : ReadOdometryFile(file, &row_problems, &lines)) names.push_back(r.frame_name);
      } else if (which == RowFile::kTimestamps) {
        for (const auto& r : ReadTimestampFile(file, &row_problems, &lines)) names.push_back(r.frame_name);
      } else {
        for (const auto& r : ReadWheelAnglesFile(file, &lines)) names.push_back(r.frame_name);
      }
    } catch (const std::exception& e) {
      Problem(file, std::string("cannot read: ") + e.what());
      return;
    }
    report_->problems.insert(report_->problems.end(), row_problems.begin(), row_problems.end());

    std::set<int> seen;
    int previous = 0;
    for (size_t i = 0; i < names.size(); ++i) {
      const std::optional<int> n = ParseFrameName(names[i], paths.id.scene, paths.id.seq);
      if (!n) {
        ProblemAt(file, lines[i], "frame name '" + names[i] + "' is not " + paths.id.scene + "_" + paths.id.seq +
                                      "_<7-digit frame>");
        continue;
      }
      if (seen.count(*n)) {
        ProblemAt(file, lines[i], "second row for frame '" + names[i] + "'");
        continue;
      }
      seen.insert(*n);
      if (*n < previous) {
        ProblemAt(file, lines[i], "frame '" + names[i] + "' comes after frame " + std::to_string(previous) +
                                      " (expected rows in frame order)");
      }
      previous = std::max(previous, *n);
      if (!images.count(*n)) {
        ProblemAt(file, lines[i], "row for frame '" + names[i] + "' but its image " +
                                      paths.ImagePath(*n).filename().string() + " is missing");
      }
    }
    // Images without a row (only when every row parsed: a bad row already
    // explains a missing one).
    if (row_problems.empty()) {
      for (const auto& [number, path] : images) {
        if (!seen.count(number)) {
          Problem(file, "no " + kind + " row for image " + path.filename().string());
        }
      }
    }
  }

  std::optional<cv::Size> CheckImage(const fs::path& path, const std::optional<cv::Size>& expected) {
    cv::Size size;
    int channels = 0;
    int depth_bits = 0;
    if (options_.decode_images) {
      const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      if (image.empty()) {
        Problem(path, "cannot decode the image (truncated or not an image)");
        return std::nullopt;
      }
      size = image.size();
      channels = image.channels();
      depth_bits = image.depth() == CV_8U ? 8 : 16;
    } else {
      std::string why;
      const std::optional<PngInfo> info = ReadPngInfo(path, &why);
      if (!info) {
        Problem(path, "cannot read the PNG header: " + why);
        return std::nullopt;
      }
      size = cv::Size(info->width, info->height);
      channels = info->color_type == 3 ? 3 : info->channels;
      depth_bits = info->bit_depth;
    }
    if (depth_bits != 8) Problem(path, "expected an 8-bit image, got " + std::to_string(depth_bits) + " bits");
    if (channels != 3 && channels != 1) {
      Problem(path, "expected a colour (3-channel) image, got " + std::to_string(channels) + " channels");
    }
    if (expected && size != *expected) {
      Problem(path, "image is " + SizeText(size) + ", expected " + SizeText(*expected) +
                        " (calibration.yaml camera size, or the sequence's first image)");
    }
    return size;
  }

  void CheckLabels(const SequencePaths& paths, const std::map<int, fs::path>& images,
                   const std::map<int, cv::Size>& sizes) {
    std::error_code ec;
    if (!fs::is_directory(paths.LabelDir(), ec)) return;  // unlabelled sequences are fine
    const std::string prefix = paths.id.scene + "_" + paths.id.seq + "_";
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(paths.LabelDir())) {
      const std::string name = entry.path().filename().string();
      if (name.compare(0, prefix.size(), prefix) == 0) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& path : files) {
      const std::string name = path.filename().string();
      std::optional<int> n;
      if (EndsWith(name, kLabelSuffix)) {
        n = ParseFrameName(name.substr(0, name.size() - std::string(kLabelSuffix).size()), paths.id.scene,
                           paths.id.seq);
      }
      if (!n) {
        Problem(path, "unexpected file name (expected " + prefix + "<7-digit frame>_gtCoarse_labelIds.png)");
        continue;
      }
      ++report_->labels;
      if (!images.count(*n)) {
        Problem(path, "label of frame " + std::to_string(*n) + " which has no image " +
                          paths.ImagePath(*n).filename().string());
      }
      const cv::Mat label = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      if (label.empty()) {
        Problem(path, "cannot decode the label PNG (truncated or not an image)");
        continue;
      }
      if (label.depth() != CV_8U || label.channels() != 1) {
        Problem(path, "expected an 8-bit single-channel label PNG (0 unlabelled, 1 floor, 2..255 obstacle), got " +
                          std::to_string(label.channels()) + " channel(s) of " +
                          (label.depth() == CV_8U ? "8" : "16") + " bits");
      }
      if (auto it = sizes.find(*n); it != sizes.end() && label.size() != it->second) {
        Problem(path, "label is " + SizeText(label.size()) + " but its image is " + SizeText(it->second) +
                          " (expected the same size)");
      }
    }
  }

  const DatasetCheckOptions& options_;
  DatasetCheckReport* report_;
  std::map<fs::path, std::optional<cv::Size>> calibration_sizes_;  // per root, checked once
};

}  // namespace

bool DatasetInfoOptions::Check(std::string* why) const {
  if (!split.empty() && split.find('/') != std::string::npos) {
    if (why) *why = "split must be a folder name such as 'train' or 'test', got '" + split + "'";
    return false;
  }
  return true;
}

bool DatasetCheckOptions::Check(std::string* why) const {
  if (!split.empty() && split.find('/') != std::string::npos) {
    if (why) *why = "split must be a folder name such as 'train' or 'test', got '" + split + "'";
    return false;
  }
  return true;
}

bool DatasetInfo::ok() const {
  if (!errors.empty()) return false;
  return std::all_of(sequences.begin(), sequences.end(), [](const SequenceInfo& s) { return s.error.empty(); });
}

std::string DatasetInfo::Table() const {
  std::set<fs::path> roots;
  for (const auto& s : sequences) roots.insert(s.root);
  const bool several_roots = roots.size() > 1;
  std::map<fs::path, int> root_index;
  int next = 1;
  for (const auto& r : roots) root_index[r] = next++;

  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header = {"split", "scene", "seq", "frames", "labelled", "distance_m", "duration_s", "image"};
  if (several_roots) header.insert(header.begin(), "root");
  rows.push_back(header);
  size_t frames = 0, labelled = 0;
  double distance = 0, duration = 0;
  std::set<std::pair<int, int>> image_sizes;
  for (const auto& s : sequences) {
    std::vector<std::string> row;
    if (several_roots) row.push_back(std::to_string(root_index[s.root]));
    row.insert(row.end(), {s.id.split, s.id.scene, s.id.seq});
    if (!s.error.empty()) {
      row.insert(row.end(), {"error", "-", "-", "-", "-"});
    } else {
      row.insert(row.end(), {std::to_string(s.frames), std::to_string(s.labelled), Fixed(s.distance_m, 2),
                             Fixed(s.duration_s, 1), SizeText(s.image_size)});
      frames += s.frames;
      labelled += s.labelled;
      distance += s.distance_m;
      duration += s.duration_s;
      if (s.image_size.area() > 0) image_sizes.insert({s.image_size.width, s.image_size.height});
    }
    rows.push_back(row);
  }
  std::string size_text = "-";
  if (image_sizes.size() == 1) size_text = SizeText(cv::Size(image_sizes.begin()->first, image_sizes.begin()->second));
  if (image_sizes.size() > 1) size_text = "mixed";
  std::vector<std::string> total;
  if (several_roots) total.push_back(std::to_string(roots.size()));
  total.insert(total.end(), {"total", "", CountText(sequences.size(), "seq"), std::to_string(frames),
                             std::to_string(labelled), Fixed(distance, 2), Fixed(duration, 1), size_text});
  rows.push_back(total);
  std::string out = FormatTable(rows, several_roots ? 4 : 3);
  if (several_roots) {
    for (const auto& [root, index] : root_index) out += "root " + std::to_string(index) + ": " + root.string() + "\n";
  }
  return out;
}

DatasetInfo RunDatasetInfoImpl(const std::vector<fs::path>& roots, const DatasetInfoOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError(why);
  if (roots.empty()) throw UsageError("give at least one dataset root or sequence folder");
  DatasetInfo info;
  std::vector<std::pair<fs::path, SequenceId>> todo;
  for (const fs::path& given : roots) {
    try {
      const DatasetSelection selection = ResolveDatasetPath(given, options.split);
      if (selection.sequences.empty()) Log().warn("{}: no sequences found", given.string());
      for (const auto& id : selection.sequences) todo.emplace_back(selection.root, id);
    } catch (const std::exception& e) {
      info.errors.push_back(e.what());
    }
  }
  ProgressOptions progress_options = options.progress;
  progress_options.quiet = progress_options.quiet || todo.empty();
  Progress progress("reading sequences", todo.size(), progress_options);
  for (const auto& [root, id] : todo) {
    SequenceInfo s;
    s.root = root;
    s.id = id;
    try {
      const Sequence seq = Sequence::Open(root, id);
      s.frames = seq.size();
      s.labelled = seq.NumLabelled();
      s.distance_m = seq.TravelledDistance();
      s.duration_s = seq.Duration();
      if (seq.size() > 0) {
        if (const auto png = ReadPngInfo(seq.frames()[0].image_path)) s.image_size = cv::Size(png->width, png->height);
      }
    } catch (const std::exception& e) {
      s.error = e.what();
    }
    info.sequences.push_back(std::move(s));
    progress.Add();
  }
  return info;
}

std::string DatasetCheckReport::Summary() const {
  std::string s = "checked " + CountText(roots, "root") + ", " + CountText(sequences, "sequence") + ", " +
                  CountText(images, "image") + ", " + CountText(labels, "label") + ", " +
                  CountText(text_files, "text file") + ": ";
  s += problems.empty() ? "no problems" : CountText(problems.size(), "problem");
  return s;
}

DatasetCheckReport RunDatasetCheckImpl(const std::vector<fs::path>& roots, const DatasetCheckOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError(why);
  if (roots.empty()) throw UsageError("give at least one dataset root or sequence folder");
  DatasetCheckReport report;
  Checker checker(options, &report);
  for (const fs::path& root : roots) checker.CheckRoot(root);
  return report;
}

}  // namespace org
