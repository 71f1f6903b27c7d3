#include "annotate/label_polygons.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "annotate/root_paths.h"
#include "capture/dataset/png_info.h"
#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"

namespace org::annotate {
namespace fs = std::filesystem;
using nlohmann::json;

void RasterizePolygon(const LabelPolygon& polygon, cv::Mat* label) {
  ORG_CHECK(label != nullptr && label->type() == CV_8UC1) << "label must be 8-bit single channel";
  ORG_CHECK(polygon.label >= 0 && polygon.label <= 255) << "label value " << polygon.label;
  const std::vector<Eigen::Vector2d>& p = polygon.points;
  const size_t n = p.size();
  if (n < 3) return;
  double min_y = p[0].y(), max_y = p[0].y();
  for (const auto& q : p) {
    min_y = std::min(min_y, q.y());
    max_y = std::max(max_y, q.y());
  }
  const int y0 = std::max(0, static_cast<int>(std::ceil(min_y)));
  const int y1 = std::min(label->rows - 1, static_cast<int>(std::floor(max_y)));
  std::vector<double> xs;
  for (int y = y0; y <= y1; ++y) {
    xs.clear();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = p[i];
      const Eigen::Vector2d& b = p[(i + 1) % n];
      // Half-open in y: the edge covers rows with min(ya, yb) <= y < max(ya, yb).
      if ((a.y() <= y && b.y() > y) || (b.y() <= y && a.y() > y)) {
        xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    }
    std::sort(xs.begin(), xs.end());
    uint8_t* row = label->ptr<uint8_t>(y);
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int xa = std::max(0, static_cast<int>(std::ceil(xs[k])));
      const int xb = std::min(label->cols, static_cast<int>(std::ceil(xs[k + 1])));
      for (int x = xa; x < xb; ++x) row[x] = static_cast<uint8_t>(polygon.label);
    }
  }
}

bool ImportPolygonsOptions::Check(std::string* why) const {
  if (polygons_path.empty()) {
    *why = "polygons_path: required (the JSON file to import)";
    return false;
  }
  return true;
}

namespace {

struct FrameJob {
  SequenceId id;
  int frame = 0;
  std::vector<LabelPolygon> polygons;
  fs::path image_path;
  fs::path label_path;
  cv::Size size;
};

[[noreturn]] void Bad(const fs::path& file, const std::string& where, const std::string& what) {
  throw FormatError(file.string(), where, what);
}

std::string StringField(const json& obj, const std::string& key, const fs::path& file, const std::string& where) {
  if (!obj.contains(key) || !obj[key].is_string()) Bad(file, where + "." + key, "expected a string");
  return obj[key].get<std::string>();
}

LabelPolygon ParsePolygon(const json& j, const fs::path& file, const std::string& where) {
  if (!j.is_object()) Bad(file, where, "expected an object {\"label\": n, \"points\": [[x, y], ...]}");
  LabelPolygon poly;
  if (!j.contains("label") || !j["label"].is_number_integer() || j["label"].get<int64_t>() < 0 ||
      j["label"].get<int64_t>() > 255) {
    Bad(file, where + ".label", "expected an integer 0..255 (0 unlabelled, 1 floor, 2.. obstacle)");
  }
  poly.label = j["label"].get<int>();
  if (!j.contains("points") || !j["points"].is_array() || j["points"].size() < 3) {
    Bad(file, where + ".points", "expected an array of at least 3 [x, y] points");
  }
  for (size_t i = 0; i < j["points"].size(); ++i) {
    const json& q = j["points"][i];
    const std::string at = where + ".points[" + std::to_string(i) + "]";
    if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number()) Bad(file, at, "expected [x, y]");
    const Eigen::Vector2d v(q[0].get<double>(), q[1].get<double>());
    if (!v.allFinite()) Bad(file, at, "expected finite numbers");
    poly.points.push_back(v);
  }
  return poly;
}

}  // namespace

ImportPolygonsSummary RunImportPolygonsImpl(const ImportPolygonsOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError(why);
  const fs::path& file = options.polygons_path;
  json doc;
  try {
    doc = json::parse(ReadTextFile(file));
  } catch (const json::parse_error& e) {
    throw FormatError(file.string(), 0, std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) Bad(file, "(top level)", "expected a JSON object");
  if (!doc.contains("format") || doc["format"] != kLabelPolygonsFormat) {
    Bad(file, "format", std::string("expected \"") + kLabelPolygonsFormat + "\"");
  }
  fs::path root = options.root;
  if (root.empty()) {
    if (!doc.contains("root")) throw UsageError(file.string() + ": no \"root\" key; give the dataset root (--root)");
    root = fs::path(StringField(doc, "root", file, "(top level)"));
    if (root.is_relative()) root = file.parent_path() / root;
  }
  if (!doc.contains("frames") || !doc["frames"].is_array()) Bad(file, "frames", "expected an array of frames");

  // Check everything first, so a bad entry late in the file writes nothing.
  std::vector<FrameJob> jobs;
  for (size_t f = 0; f < doc["frames"].size(); ++f) {
    const json& jf = doc["frames"][f];
    const std::string where = "frames[" + std::to_string(f) + "]";
    if (!jf.is_object()) Bad(file, where, "expected an object");
    FrameJob job;
    job.id = SequenceId{StringField(jf, "split", file, where), StringField(jf, "scene", file, where),
                        StringField(jf, "seq", file, where)};
    if (!jf.contains("frame") || !jf["frame"].is_number_integer() || jf["frame"].get<int64_t>() < 1) {
      Bad(file, where + ".frame", "expected a frame number >= 1");
    }
    job.frame = jf["frame"].get<int>();
    if (!jf.contains("polygons") || !jf["polygons"].is_array()) Bad(file, where + ".polygons", "expected an array");
    for (size_t k = 0; k < jf["polygons"].size(); ++k) {
      job.polygons.push_back(ParsePolygon(jf["polygons"][k], file, where + ".polygons[" + std::to_string(k) + "]"));
    }
    const SequencePaths paths{root, job.id};
    job.image_path = paths.ImagePath(job.frame);
    job.label_path = paths.LabelPath(job.frame);
    for (const std::string* part : {&job.id.split, &job.id.scene, &job.id.seq}) {
      if (part->empty() || part->find('/') != std::string::npos || *part == ".." || *part == ".") {
        Bad(file, where, "split, scene and seq must be plain folder names, got '" + *part + "'");
      }
    }
    if (!IsInsideRoot(root, job.image_path, &why) || !IsInsideRoot(root, job.label_path, &why)) Bad(file, where, why);
    const std::optional<PngInfo> info = ReadPngInfo(job.image_path, &why);
    if (!info) Bad(file, where, "no image for this frame: " + why);
    job.size = cv::Size(info->width, info->height);
    jobs.push_back(std::move(job));
  }

  ImportPolygonsSummary summary;
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  Progress progress("import labels", jobs.size(), progress_options);
  for (const FrameJob& job : jobs) {
    cv::Mat label = cv::Mat::zeros(job.size, CV_8UC1);
    if (options.merge && fs::exists(job.label_path)) {
      const Sequence seq = Sequence::Open(root, job.id);
      for (size_t i = 0; i < seq.size(); ++i) {
        if (seq.frames()[i].number == job.frame) label = seq.ReadLabel(i).value_or(label);
      }
    }
    for (const LabelPolygon& poly : job.polygons) RasterizePolygon(poly, &label);
    WriteImageAtomic(job.label_path, label);
    summary.frames_written++;
    summary.polygons_painted += static_cast<int>(job.polygons.size());
    summary.written.push_back(job.label_path);
    progress.Add();
  }
  return summary;
}

}  // namespace org::annotate
