#pragma once

// Polygons to label images (`org annotate import --polygons file.json`), for
// labels drawn by scripts or other tools.
//
// A pixel (x, y) is inside a polygon when its centre (x, y) (formats.md s.1:
// pixel centres at integer coordinates) is inside by the even-odd rule, with
// the scanline convention that an edge counts on the row of its upper end and
// not its lower end, and x crossings are rounded as ceil(x_cross) <= x <
// ceil(x_right). The page's polygon tool (web/labels.js) uses the same rule,
// so a polygon drawn there and the same polygon imported give the same pixels.
//
// Input (JSON, `org-label-polygons/1`):
//
//   { "format": "org-label-polygons/1",
//     "root": "path/to/dataset",              // optional; relative to the file; --root overrides
//     "frames": [
//       { "split": "train", "scene": "s", "seq": "001", "frame": 3,   // 1-based frame number
//         "polygons": [ { "label": 1, "points": [[x, y], [x, y], ...] }, ... ] } ] }
//
// Polygons are painted in order (later ones over earlier ones) on an image of
// the frame's size, zeros (unlabelled) or the existing label with `merge`.
// label: 0 unlabelled, 1 floor, 2..255 obstacle instance (formats.md s.2).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace org::annotate {

inline constexpr const char* kLabelPolygonsFormat = "org-label-polygons/1";

struct LabelPolygon {
  int label = 1;                        // value painted, 0..255
  std::vector<Eigen::Vector2d> points;  // pixels, >= 3
};

// Paints `polygon` into the 8-bit single-channel `label` (rule above).
void RasterizePolygon(const LabelPolygon& polygon, cv::Mat* label);

struct ImportPolygonsOptions {
  std::filesystem::path polygons_path;  // the JSON file (required)
  std::filesystem::path root;           // dataset root; empty: the file's "root" key
  bool merge = false;                   // paint over the existing label instead of zeros
  bool quiet = false;                   // no progress output

  bool Check(std::string* why) const;
};

struct ImportPolygonsSummary {
  int frames_written = 0;
  int polygons_painted = 0;
  std::vector<std::filesystem::path> written;  // label PNGs, in input order
};

// Reads the JSON (FormatError naming the file and the JSON path, e.g.
// "frames[2].polygons[0].points", on any bad value), paints each frame's
// polygons and writes its label PNG atomically (images are never touched).
// Every frame is checked before anything is written.
ImportPolygonsSummary RunImportPolygonsImpl(const ImportPolygonsOptions& options);

}  // namespace org::annotate
