#include "capture/dataset/sequence.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "capture/dataset/png_info.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/yaml_fields.h"

namespace org {
namespace fs = std::filesystem;
namespace {

constexpr const char* kImageSuffix = "_image.png";
constexpr const char* kLabelSuffix = "_gtCoarse_labelIds.png";
constexpr int kOdometryColumns = 15;   // name + 14 numbers
constexpr int kTimestampColumns = 3;   // name + 2 numbers
constexpr const char* kOdometryHeader = "# name t x y z qx qy qz qw vx vy vz wx wy wz";
constexpr const char* kTimestampHeader = "# name image_time odometry_time";

// Receives one problem; either throws (the strict readers) or collects.
using ProblemSink = std::function<void(const FormatError&)>;

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<std::string> SplitWhitespace(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream ss(line);
  std::string token;
  while (ss >> token) tokens.push_back(token);
  return tokens;
}

// Strict number parse: the whole token, finite.
std::optional<double> ParseNumber(const std::string& token) {
  double value = 0;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (begin != end && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// Calls `row(line_number, tokens)` for every non-comment, non-empty line.
void ForEachRow(const std::string& text, const std::function<void(int, const std::vector<std::string>&)>& row) {
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    row(line_number, SplitWhitespace(line));
  }
}

// Parses tokens[1..] as numbers; reports the first bad one.
bool ParseNumbers(const std::vector<std::string>& tokens, const std::vector<const char*>& names,
                  const std::string& file, int line, const ProblemSink& sink, std::vector<double>* out) {
  out->clear();
  for (size_t i = 1; i < tokens.size(); ++i) {
    const std::optional<double> v = ParseNumber(tokens[i]);
    if (!v) {
      sink(FormatError(file, line,
                       "column " + std::to_string(i + 1) + " (" + names[i - 1] +
                           "): expected a finite number, got '" + tokens[i] + "'"));
      return false;
    }
    out->push_back(*v);
  }
  return true;
}

std::vector<OdometryRecord> ParseOdometry(const fs::path& path, const ProblemSink& sink,
                                          std::vector<int>* lines = nullptr) {
  const std::string file = path.string();
  const std::string text = ReadTextFile(path);
  static const std::vector<const char*> kNames = {"t",  "x",  "y",  "z",  "qx", "qy", "qz",
                                                  "qw", "vx", "vy", "vz", "wx", "wy", "wz"};
  std::vector<OdometryRecord> records;
  std::optional<double> last_time;
  ForEachRow(text, [&](int line, const std::vector<std::string>& tokens) {
    if (static_cast<int>(tokens.size()) != kOdometryColumns) {
      sink(FormatError(file, line,
                       "expected " + std::to_string(kOdometryColumns) +
                           " columns (name t x y z qx qy qz qw vx vy vz wx wy wz), got " +
                           std::to_string(tokens.size())));
      return;
    }
    std::vector<double> v;
    if (!ParseNumbers(tokens, kNames, file, line, sink, &v)) return;
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // w, x, y, z
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      sink(FormatError(file, line,
                       "expected a unit quaternion (qx qy qz qw), |q| = " + FormatDouble(q.norm())));
      return;
    }
    if (last_time && v[0] < *last_time) {
      sink(FormatError(file, line,
                       "time stamp goes backwards: " + FormatDouble(v[0]) + " after " + FormatDouble(*last_time)));
      return;
    }
    last_time = v[0];
    OdometryRecord r;
    r.frame_name = tokens[0];
    r.time = v[0];
    r.odom_from_base = Rigid3(q, Eigen::Vector3d(v[1], v[2], v[3]));
    r.linear_velocity = Eigen::Vector3d(v[8], v[9], v[10]);
    r.angular_velocity = Eigen::Vector3d(v[11], v[12], v[13]);
    records.push_back(std::move(r));
    if (lines) lines->push_back(line);
  });
  return records;
}

std::vector<TimestampRecord> ParseTimestamps(const fs::path& path, const ProblemSink& sink,
                                             std::vector<int>* lines = nullptr) {
  const std::string file = path.string();
  const std::string text = ReadTextFile(path);
  static const std::vector<const char*> kNames = {"image_time", "odometry_time"};
  std::vector<TimestampRecord> records;
  std::optional<double> last_time;
  ForEachRow(text, [&](int line, const std::vector<std::string>& tokens) {
    if (static_cast<int>(tokens.size()) != kTimestampColumns) {
      sink(FormatError(file, line,
                       "expected " + std::to_string(kTimestampColumns) +
                           " columns (name image_time odometry_time), got " + std::to_string(tokens.size())));
      return;
    }
    std::vector<double> v;
    if (!ParseNumbers(tokens, kNames, file, line, sink, &v)) return;
    if (last_time && v[0] < *last_time) {
      sink(FormatError(file, line,
                       "image time stamp goes backwards: " + FormatDouble(v[0]) + " after " +
                           FormatDouble(*last_time)));
      return;
    }
    last_time = v[0];
    records.push_back(TimestampRecord{tokens[0], v[0], v[1]});
    if (lines) lines->push_back(line);
  });
  return records;
}

const ProblemSink kThrow = [](const FormatError& e) { throw e; };

ProblemSink Collect(std::vector<std::string>* problems) {
  ORG_CHECK(problems != nullptr);
  return [problems](const FormatError& e) { problems->push_back(e.what()); };
}

std::string FrameSuffixName(const std::string& filename, const std::string& suffix) {
  return filename.substr(0, filename.size() - suffix.size());
}

// Files in `dir` whose name is "<scene>_<seq>_<frame>" + suffix, by frame number.
std::map<int, fs::path> FramesInFolder(const fs::path& dir, const SequenceId& id, const std::string& suffix) {
  std::map<int, fs::path> frames;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return frames;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (!EndsWith(name, suffix)) continue;
    const std::optional<int> n = ParseFrameName(FrameSuffixName(name, suffix), id.scene, id.seq);
    if (n) frames[*n] = entry.path();
  }
  return frames;
}

std::string OdometryLine(const OdometryRecord& r) {
  const Eigen::Quaterniond& q = r.odom_from_base.rotation;
  const Eigen::Vector3d& p = r.odom_from_base.translation;
  std::string line = r.frame_name;
  for (double v : {r.time, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w(), r.linear_velocity.x(),
                   r.linear_velocity.y(), r.linear_velocity.z(), r.angular_velocity.x(), r.angular_velocity.y(),
                   r.angular_velocity.z()}) {
    line += ' ';
    line += FormatDouble(v);
  }
  return line;
}

void CheckFinite(double v, const std::string& what) {
  ORG_CHECK(std::isfinite(v)) << what << " must be finite, got " << v;
}

}  // namespace

std::string FrameName(const std::string& scene, const std::string& seq, int frame_number) {
  char digits[16];
  std::snprintf(digits, sizeof(digits), "%07d", frame_number);
  return scene + "_" + seq + "_" + digits;
}

std::optional<int> ParseFrameName(const std::string& name, const std::string& scene, const std::string& seq) {
  const std::string prefix = scene + "_" + seq + "_";
  if (name.size() != prefix.size() + 7 || name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  int number = 0;
  for (size_t i = prefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return std::nullopt;
    number = number * 10 + (name[i] - '0');
  }
  if (number < 1) return std::nullopt;
  return number;
}

fs::path SequencePaths::ImageDir() const { return root / "image" / id.split / id.scene / id.seq; }
fs::path SequencePaths::ImagePath(int frame_number) const {
  return ImageDir() / (FrameName(id.scene, id.seq, frame_number) + kImageSuffix);
}
fs::path SequencePaths::LabelDir() const { return root / "gtCoarse_Segmentation" / id.split / id.scene; }
fs::path SequencePaths::LabelPath(int frame_number) const {
  return LabelDir() / (FrameName(id.scene, id.seq, frame_number) + kLabelSuffix);
}
fs::path SequencePaths::OdometryPath() const {
  return root / "odometry" / id.split / id.scene / (id.scene + "_" + id.seq + "_odom.txt");
}
fs::path SequencePaths::TimestampPath() const {
  return root / "timestamp" / id.split / id.scene / (id.scene + "_" + id.seq + "_ts.txt");
}

// ---------------------------------------------------------------- text files

std::vector<OdometryRecord> ReadOdometryFile(const fs::path& path) { return ParseOdometry(path, kThrow); }
std::vector<OdometryRecord> ReadOdometryFile(const fs::path& path, std::vector<std::string>* problems,
                                             std::vector<int>* lines) {
  return ParseOdometry(path, Collect(problems), lines);
}
std::vector<TimestampRecord> ReadTimestampFile(const fs::path& path) { return ParseTimestamps(path, kThrow); }
std::vector<TimestampRecord> ReadTimestampFile(const fs::path& path, std::vector<std::string>* problems,
                                               std::vector<int>* lines) {
  return ParseTimestamps(path, Collect(problems), lines);
}

void WriteOdometryFile(const fs::path& path, const std::vector<OdometryRecord>& records) {
  std::string text = std::string(kOdometryHeader) + "\n";
  for (const auto& r : records) {
    ORG_CHECK(!r.frame_name.empty() && r.frame_name.find_first_of(" \t\n") == std::string::npos)
        << "odometry record needs a frame name without spaces, got '" << r.frame_name << "'";
    text += OdometryLine(r);
    text += '\n';
  }
  WriteFileAtomic(path, text);
}

void WriteTimestampFile(const fs::path& path, const std::vector<TimestampRecord>& records) {
  std::string text = std::string(kTimestampHeader) + "\n";
  for (const auto& r : records) {
    ORG_CHECK(!r.frame_name.empty() && r.frame_name.find_first_of(" \t\n") == std::string::npos)
        << "timestamp record needs a frame name without spaces, got '" << r.frame_name << "'";
    text += r.frame_name + " " + FormatDouble(r.image_time) + " " + FormatDouble(r.odometry_time) + "\n";
  }
  WriteFileAtomic(path, text);
}

// ---------------------------------------------------------------- Sequence

Sequence Sequence::Open(const fs::path& root, const SequenceId& id) {
  Sequence s;
  s.paths_ = SequencePaths{root, id};
  const fs::path image_dir = s.paths_.ImageDir();
  std::error_code ec;
  if (!fs::is_directory(image_dir, ec)) {
    throw Error(image_dir.string() + ": sequence image folder not found");
  }
  const std::map<int, fs::path> images = FramesInFolder(image_dir, id, kImageSuffix);
  const std::map<int, fs::path> labels = FramesInFolder(s.paths_.LabelDir(), id, kLabelSuffix);
  for (const auto& [number, path] : labels) {
    if (!images.count(number)) {
      throw Error(path.string() + ": label of frame " + std::to_string(number) + " which has no image " +
                  s.paths_.ImagePath(number).filename().string());
    }
  }

  const fs::path odom_path = s.paths_.OdometryPath();
  if (!fs::exists(odom_path, ec)) throw Error(odom_path.string() + ": odometry file not found");
  std::vector<int> odom_lines;
  const std::vector<OdometryRecord> odometry = ParseOdometry(odom_path, kThrow, &odom_lines);
  const std::string odom_file = odom_path.string();

  // One row per image, same names, same (capture) order.
  size_t row = 0;
  for (const auto& [number, path] : images) {
    const std::string name = FrameName(id.scene, id.seq, number);
    if (row >= odometry.size()) {
      throw Error(odom_file + ": " + std::to_string(odometry.size()) + " odometry rows for " +
                  std::to_string(images.size()) + " images; no row for image " + path.filename().string());
    }
    const std::string& row_name = odometry[row].frame_name;
    if (row_name != name) {
      const std::optional<int> row_number = ParseFrameName(row_name, id.scene, id.seq);
      if (row_number && !images.count(*row_number)) {
        throw FormatError(odom_file, odom_lines[row],
                          "row for frame '" + row_name + "' but its image " +
                              s.paths_.ImagePath(*row_number).filename().string() + " is missing");
      }
      throw FormatError(odom_file, odom_lines[row],
                        "row " + std::to_string(row + 1) + " is for frame '" + row_name + "' but image " +
                            std::to_string(row + 1) + " in frame order is '" + name +
                            "' (expected one row per image, in frame order)");
    }
    Frame f;
    f.number = number;
    f.name = name;
    f.image_path = path;
    if (auto it = labels.find(number); it != labels.end()) f.label_path = it->second;
    f.odometry = odometry[row];
    s.frames_.push_back(std::move(f));
    ++row;
  }
  if (odometry.size() != images.size()) {
    throw FormatError(odom_file, odom_lines[images.size()],
                      std::to_string(odometry.size()) + " odometry rows for " + std::to_string(images.size()) +
                          " images; this row is for frame '" + odometry[images.size()].frame_name +
                          "' which has no image");
  }

  const fs::path ts_path = s.paths_.TimestampPath();
  if (fs::exists(ts_path, ec)) {
    std::vector<int> ts_lines;
    const std::vector<TimestampRecord> stamps = ParseTimestamps(ts_path, kThrow, &ts_lines);
    for (size_t i = 0; i < stamps.size() && i < s.frames_.size(); ++i) {
      if (stamps[i].frame_name != s.frames_[i].name) {
        throw FormatError(ts_path.string(), ts_lines[i],
                          "row " + std::to_string(i + 1) + " is for frame '" + stamps[i].frame_name +
                              "', expected '" + s.frames_[i].name + "' (one row per image, in frame order)");
      }
      s.frames_[i].timestamp = stamps[i];
    }
    if (stamps.size() != s.frames_.size()) {
      throw Error(ts_path.string() + ": " + std::to_string(stamps.size()) + " time stamp rows for " +
                  std::to_string(s.frames_.size()) + " images (expected one row per image)");
    }
  }
  return s;
}

cv::Mat Sequence::ReadImage(size_t index) const {
  ORG_CHECK_LT(index, frames_.size());
  const fs::path& path = frames_[index].image_path;
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (image.empty()) throw Error(path.string() + ": cannot read image (missing or not a valid image file)");
  return image;
}

std::optional<cv::Mat> Sequence::ReadLabel(size_t index) const {
  ORG_CHECK_LT(index, frames_.size());
  const Frame& f = frames_[index];
  if (!f.label_path) return std::nullopt;
  const std::string file = f.label_path->string();
  cv::Mat label = cv::imread(file, cv::IMREAD_UNCHANGED);
  if (label.empty()) throw Error(file + ": cannot read label image (missing or not a valid PNG)");
  if (label.depth() != CV_8U || label.channels() != 1) {
    throw Error(file + ": expected an 8-bit single-channel label PNG, got " + std::to_string(label.channels()) +
                          " channel(s) of " + (label.depth() == CV_8U ? "8" : "16 or more") + " bits");
  }
  cv::Size image_size;
  if (const auto info = ReadPngInfo(f.image_path)) {
    image_size = cv::Size(info->width, info->height);
  } else {
    image_size = ReadImage(index).size();
  }
  if (label.size() != image_size) {
    throw Error(file + ": label is " + std::to_string(label.cols) + "x" + std::to_string(label.rows) +
                          " but its image is " + std::to_string(image_size.width) + "x" +
                          std::to_string(image_size.height) + " (expected the same size)");
  }
  return label;
}

double Sequence::TravelledDistance() const {
  double distance = 0;
  for (size_t i = 1; i < frames_.size(); ++i) {
    distance += (frames_[i].odometry.odom_from_base.translation - frames_[i - 1].odometry.odom_from_base.translation)
                    .norm();
  }
  return distance;
}

double Sequence::Duration() const {
  if (frames_.size() < 2) return 0.0;
  return frames_.back().odometry.time - frames_.front().odometry.time;
}

size_t Sequence::NumLabelled() const {
  return static_cast<size_t>(std::count_if(frames_.begin(), frames_.end(),
                                           [](const Frame& f) { return f.label_path.has_value(); }));
}

// ---------------------------------------------------------------- Dataset

Dataset Dataset::Open(const fs::path& root) {
  Dataset d;
  d.root_ = root;
  std::error_code ec;
  if (!fs::exists(root, ec)) throw Error(root.string() + ": no such dataset folder");
  const fs::path image_root = root / "image";
  if (!fs::is_directory(image_root, ec)) {
    throw Error(root.string() + ": not a dataset root (expected an image/<split>/<scene>/<seq>/ folder tree)");
  }
  auto subdirs = [](const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_directory() && e.path().filename().string()[0] != '.') names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  };
  for (const auto& split : subdirs(image_root)) {
    for (const auto& scene : subdirs(image_root / split)) {
      for (const auto& seq : subdirs(image_root / split / scene)) {
        d.sequences_.push_back(SequenceId{split, scene, seq});
      }
    }
  }
  return d;
}

std::vector<SequenceId> Dataset::Sequences(const std::string& split) const {
  if (split.empty()) return sequences_;
  std::vector<SequenceId> out;
  std::copy_if(sequences_.begin(), sequences_.end(), std::back_inserter(out),
               [&](const SequenceId& id) { return id.split == split; });
  return out;
}

DatasetSelection ResolveDatasetPath(const fs::path& path, const std::string& split) {
  fs::path p = path.lexically_normal();
  if (p.has_relative_path() && p.filename().empty()) p = p.parent_path();  // trailing '/'
  std::error_code ec;
  if (!fs::exists(p, ec)) throw Error(path.string() + ": no such file or folder");
  DatasetSelection selection;
  if (fs::is_directory(p / "image", ec)) {
    selection.root = p;
    selection.sequences = Dataset::Open(p).Sequences(split);
    return selection;
  }
  // ROOT/image/<split>/<scene>/<seq>
  const fs::path abs = fs::absolute(p).lexically_normal();
  const fs::path seq = abs.filename();
  const fs::path scene = abs.parent_path().filename();
  const fs::path sp = abs.parent_path().parent_path().filename();
  const fs::path image = abs.parent_path().parent_path().parent_path().filename();
  if (fs::is_directory(p, ec) && image == "image" && !seq.empty() && !scene.empty() && !sp.empty()) {
    // Keep the root as the user wrote it (relative stays relative) when possible.
    fs::path root = p / ".." / ".." / ".." / "..";
    root = root.lexically_normal();
    if (root.empty()) root = ".";
    selection.root = root;
    SequenceId id{sp.string(), scene.string(), seq.string()};
    if (split.empty() || split == id.split) selection.sequences.push_back(id);
    return selection;
  }
  throw Error(path.string() +
              ": not a dataset root (no image/ folder) nor a sequence folder ROOT/image/<split>/<scene>/<seq>");
}

// ---------------------------------------------------------------- SequenceWriter

SequenceWriter::SequenceWriter(const fs::path& root, const SequenceId& id) : paths_{root, id} {
  ORG_CHECK(!id.split.empty() && !id.scene.empty() && !id.seq.empty()) << "incomplete sequence id " << id.ToString();
  const bool three_digits = id.seq.size() == 3 && std::all_of(id.seq.begin(), id.seq.end(), [](unsigned char c) {
                              return std::isdigit(c) != 0;
                            });
  ORG_CHECK(three_digits)
      << "sequence number must be three digits, got '" << id.seq << "'";
  std::error_code ec;
  if (fs::exists(paths_.OdometryPath(), ec) || !FramesInFolder(paths_.ImageDir(), id, kImageSuffix).empty()) {
    throw Error("sequence " + id.ToString() + " already exists under " + root.string() +
                " (refusing to overwrite it; remove it or choose another sequence number)");
  }
  fs::create_directories(paths_.ImageDir(), ec);
  if (ec) throw Error("cannot create folder " + paths_.ImageDir().string() + ": " + ec.message());
}

SequenceWriter::~SequenceWriter() {
  if (odometry_.size() <= frames_written_to_text_) return;
  try {
    Finish();
  } catch (const std::exception& e) {
    Log().error("could not write the text files of sequence {}: {}", paths_.id.ToString(), e.what());
  }
}

void SequenceWriter::AddFrame(const cv::Mat& bgr, const OdometryRecord& odometry, const TimestampRecord& timestamp,
                              const cv::Mat& label) {
  const int number = num_frames() + 1;
  const std::string name = FrameName(paths_.id.scene, paths_.id.seq, number);
  ORG_CHECK(!bgr.empty() && bgr.depth() == CV_8U && (bgr.channels() == 3 || bgr.channels() == 1))
      << "frame " << number << ": expected an 8-bit BGR (or grey) image";
  if (number == 1) image_size_ = bgr.size();
  ORG_CHECK(bgr.size() == image_size_) << "frame " << number << " is " << bgr.cols << "x" << bgr.rows
                                       << ", earlier frames " << image_size_.width << "x" << image_size_.height;
  if (!label.empty()) {
    ORG_CHECK(label.type() == CV_8UC1 && label.size() == bgr.size())
        << "frame " << number << ": label must be 8-bit single channel of the image's size";
  }
  OdometryRecord o = odometry;
  TimestampRecord t = timestamp;
  if (o.frame_name.empty()) o.frame_name = name;
  if (t.frame_name.empty()) t.frame_name = name;
  ORG_CHECK(o.frame_name == name) << "odometry record named '" << o.frame_name << "' for frame " << name;
  ORG_CHECK(t.frame_name == name) << "timestamp record named '" << t.frame_name << "' for frame " << name;
  CheckFinite(o.time, "odometry time");
  CheckFinite(t.image_time, "image time");
  CheckFinite(t.odometry_time, "odometry time of the timestamp record");
  ORG_CHECK(o.odom_from_base.translation.allFinite() && o.odom_from_base.rotation.coeffs().allFinite() &&
            o.linear_velocity.allFinite() && o.angular_velocity.allFinite())
      << "frame " << name << ": non-finite pose or velocity";
  ORG_CHECK(std::abs(o.odom_from_base.rotation.norm() - 1.0) <= kQuaternionNormTolerance)
      << "frame " << name << ": non-unit quaternion";
  if (!odometry_.empty()) {
    ORG_CHECK(o.time >= odometry_.back().time) << "frame " << name << ": odometry time goes backwards";
    ORG_CHECK(t.image_time >= timestamps_.back().image_time) << "frame " << name << ": image time goes backwards";
  }
  o.odom_from_base.rotation.normalize();

  WriteImageAtomic(paths_.ImagePath(number), bgr);
  if (!label.empty()) WriteImageAtomic(paths_.LabelPath(number), label);
  odometry_.push_back(std::move(o));
  timestamps_.push_back(std::move(t));
  if (num_frames() % kSequenceWriterFlushEvery == 0) Finish();
}

void SequenceWriter::Finish() {
  if (odometry_.size() == frames_written_to_text_ && fs::exists(paths_.OdometryPath())) return;
  WriteOdometryFile(paths_.OdometryPath(), odometry_);
  WriteTimestampFile(paths_.TimestampPath(), timestamps_);
  frames_written_to_text_ = odometry_.size();
}

}  // namespace org
