#include "calib/target_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <apriltag/tag36h11.h>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace org::calib {

namespace {

// Rectangles of one tag: border ring and black data bits, in target coords.
void AddTagRects(const CalibrationTarget& target, int tag_id, const apriltag_family_t* fam,
                 std::vector<TargetRect>* rects) {
  const std::array<Eigen::Vector3d, 4> sq = target.TagSquare(tag_id);
  double x0 = sq[0].x(), y0 = sq[0].y();
  for (const auto& p : sq) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
  }
  const double b = target.TagBitSize();
  const int n = kAprilgridTagBits;
  // bits[by][bx], by counted from the top of the tag (image row order).
  std::vector<std::vector<bool>> black(n, std::vector<bool>(n, true));
  const uint64_t code = fam->codes[tag_id];
  const int shift = kAprilgridBorderBits - 1;
  for (uint32_t i = 0; i < fam->nbits; ++i) {
    const bool white = (code >> (fam->nbits - 1 - i)) & 1ULL;
    black[fam->bit_y[i] + shift][fam->bit_x[i] + shift] = !white;
  }
  for (int by = 0; by < n; ++by) {
    // Merge runs of black cells in a row into one rectangle.
    int bx = 0;
    while (bx < n) {
      if (!black[by][bx]) {
        ++bx;
        continue;
      }
      int end = bx;
      while (end < n && black[by][end]) ++end;
      TargetRect r;
      r.min = Eigen::Vector2d(x0 + bx * b, y0 + (n - 1 - by) * b);
      r.max = Eigen::Vector2d(x0 + end * b, y0 + (n - by) * b);
      rects->push_back(r);
      bx = end;
    }
  }
}

}  // namespace

std::vector<TargetRect> TargetBlackRects(const CalibrationTarget& target) {
  std::vector<TargetRect> rects;
  if (target.type == TargetType::kCheckerboard) {
    for (int i = 0; i < target.NumSquaresX(); ++i) {
      for (int j = 0; j < target.NumSquaresY(); ++j) {
        if (target.SquareIsBlack(i, j)) rects.push_back(target.Square(i, j));
      }
    }
    return rects;
  }
  apriltag_family_t* fam = tag36h11_create();
  for (int t = 0; t < target.NumTags(); ++t) AddTagRects(target, t, fam, &rects);
  tag36h11_destroy(fam);
  for (const TargetRect& r : target.CornerSquares()) rects.push_back(r);
  return rects;
}

TargetRaster RasterizeTarget(const CalibrationTarget& target, double px_per_m, double margin_m) {
  ORG_CHECK(px_per_m > 0 && margin_m >= 0) << "px_per_m " << px_per_m << " margin " << margin_m;
  const TargetRect ext = target.Extent();
  TargetRaster out;
  out.px_per_m = px_per_m;
  out.x_min = ext.min.x() - margin_m;
  out.y_max = ext.max.y() + margin_m;
  const int w = static_cast<int>(std::ceil((ext.max.x() - ext.min.x() + 2 * margin_m) * px_per_m));
  const int h = static_cast<int>(std::ceil((ext.max.y() - ext.min.y() + 2 * margin_m) * px_per_m));
  ORG_CHECK(w > 0 && h > 0 && static_cast<double>(w) * h < 4e8) << "raster of " << w << "x" << h << " px";
  out.image = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  for (const TargetRect& r : TargetBlackRects(target)) {
    // Pixel u covers [x_min + u / ppm, x_min + (u+1) / ppm]; fill the covered ones.
    const int u0 = static_cast<int>(std::lround((r.min.x() - out.x_min) * px_per_m));
    const int u1 = static_cast<int>(std::lround((r.max.x() - out.x_min) * px_per_m));
    const int v0 = static_cast<int>(std::lround((out.y_max - r.max.y()) * px_per_m));
    const int v1 = static_cast<int>(std::lround((out.y_max - r.min.y()) * px_per_m));
    const cv::Rect rect = cv::Rect(u0, v0, u1 - u0, v1 - v0) & cv::Rect(0, 0, w, h);
    if (rect.area() > 0) out.image(rect).setTo(0);
  }
  return out;
}

bool TargetPrintOptions::Check(std::string* why) const {
  if (!(margin_m >= 0)) {
    if (why) *why = "margin must be >= 0";
    return false;
  }
  if (!(dpi >= 10 && dpi <= 2400)) {
    if (why) *why = "dpi must be in [10, 2400]";
    return false;
  }
  return true;
}

std::string TargetPdf(const CalibrationTarget& target, double margin_m) {
  constexpr double kPointsPerMetre = 72.0 / 0.0254;
  const TargetRect ext = target.Extent();
  const double x_min = ext.min.x() - margin_m, y_min = ext.min.y() - margin_m;
  const double width = (ext.max.x() - ext.min.x() + 2 * margin_m) * kPointsPerMetre;
  const double height = (ext.max.y() - ext.min.y() + 2 * margin_m) * kPointsPerMetre;
  std::ostringstream content;
  content.precision(4);
  content << std::fixed << "0 g\n";
  for (const TargetRect& r : TargetBlackRects(target)) {
    content << (r.min.x() - x_min) * kPointsPerMetre << ' ' << (r.min.y() - y_min) * kPointsPerMetre << ' '
            << (r.max.x() - r.min.x()) * kPointsPerMetre << ' ' << (r.max.y() - r.min.y()) * kPointsPerMetre
            << " re\n";
  }
  content << "f\n";
  const std::string stream = content.str();

  std::vector<std::string> objects;
  objects.push_back("<< /Type /Catalog /Pages 2 0 R >>");
  objects.push_back("<< /Type /Pages /Kids [3 0 R] /Count 1 >>");
  std::ostringstream page;
  page.precision(4);
  page << std::fixed << "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " << width << ' ' << height
       << "] /Contents 4 0 R /Resources << >> >>";
  objects.push_back(page.str());
  objects.push_back("<< /Length " + std::to_string(stream.size()) + " >>\nstream\n" + stream + "endstream");
  std::ostringstream info;
  info << "<< /Title (" << target.Describe() << ") /Producer (org calib target-pdf) >>";
  objects.push_back(info.str());

  std::string pdf = "%PDF-1.4\n";
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
  }
  const size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n0000000000 65535 f \n";
  for (size_t off : offsets) {
    char line[32];
    std::snprintf(line, sizeof(line), "%010zu 00000 n \n", off);
    pdf += line;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) + " /Root 1 0 R /Info 5 0 R >>\nstartxref\n" +
         std::to_string(xref) + "\n%%EOF\n";
  return pdf;
}

void WriteTargetPrintout(const CalibrationTarget& target, const std::filesystem::path& path,
                         const TargetPrintOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("target printout: " + why);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".pdf") {
    WriteFileAtomic(path, TargetPdf(target, options.margin_m));
  } else if (ext == ".png") {
    const TargetRaster raster = RasterizeTarget(target, options.dpi / 0.0254, options.margin_m);
    WriteImageAtomic(path, raster.image);
  } else {
    throw UsageError("target printout " + path.string() + ": expected a .pdf or .png file name");
  }
}

cv::Mat RenderTargetView(const CalibrationTarget& target, const CameraModel& camera,
                         const Rigid3& camera_from_target, const TargetViewRenderOptions& options) {
  ORG_CHECK(options.supersample >= 1) << "supersample " << options.supersample;
  const int ss = options.supersample;
  const CameraModel hi = camera.Scaled(ss);
  const Rigid3 target_from_camera = camera_from_target.Inverse();
  const Eigen::Matrix3d r = target_from_camera.RotationMatrix();
  const Eigen::Vector3d c = target_from_camera.translation;  // camera centre in the target frame

  // Texture resolution from the nearest board corner, capped at 8192 texels
  // along the board.
  const TargetRect ext = target.Extent();
  double z_min = 1e9;
  for (double x : {ext.min.x(), ext.max.x()}) {
    for (double y : {ext.min.y(), ext.max.y()}) {
      z_min = std::min(z_min, (camera_from_target * Eigen::Vector3d(x, y, 0)).z());
    }
  }
  const double span = std::max(ext.max.x() - ext.min.x(), ext.max.y() - ext.min.y());
  // Rectangle edges snap to texels: 4 texels per supersampled pixel keeps
  // that error below ~0.05 px.
  double ppm = 4.0 * hi.fx / std::max(z_min, 1e-3);
  ppm = std::clamp(ppm, 200.0, 8192.0 / span);
  const double margin = 0.1 * span;
  const TargetRaster tex = RasterizeTarget(target, ppm, margin);

  cv::Mat map_x(hi.height, hi.width, CV_32FC1), map_y(hi.height, hi.width, CV_32FC1);
  for (int v = 0; v < hi.height; ++v) {
    float* mx = map_x.ptr<float>(v);
    float* my = map_y.ptr<float>(v);
    for (int u = 0; u < hi.width; ++u) {
      const Eigen::Vector3d dir = r * hi.Unproject(Eigen::Vector2d(u, v));
      mx[u] = my[u] = -1e6f;
      if (std::abs(dir.z()) < 1e-12) continue;
      const double s = -c.z() / dir.z();
      if (s <= 0) continue;
      const Eigen::Vector3d p = c + s * dir;
      mx[u] = static_cast<float>((p.x() - tex.x_min) * ppm - 0.5);
      my[u] = static_cast<float>((tex.y_max - p.y()) * ppm - 0.5);
    }
  }
  cv::Mat hi_image;
  cv::remap(tex.image, hi_image, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(options.background));
  cv::Mat image;
  if (ss > 1) {
    cv::resize(hi_image, image, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  } else {
    image = hi_image;
  }
  if (options.blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), options.blur_sigma_px);
  if (options.noise_sigma > 0) {
    cv::Mat noise(image.size(), CV_32FC1);
    cv::RNG rng(options.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0, options.noise_sigma);
    cv::Mat f;
    image.convertTo(f, CV_32FC1);
    f += noise;
    f.convertTo(image, CV_8UC1);
  }
  return image;
}

}  // namespace org::calib
