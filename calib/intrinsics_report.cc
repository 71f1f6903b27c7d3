#include "calib/intrinsics_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace org::calib {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string Fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, a);
  return buf;
}

cv::Scalar ViewColour(int view) {
  // Distinct hues, BGR.
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((view * 37) % 180, 200, 230)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.5, cv::Scalar colour = {0, 0, 0}) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

CoverageCheck CheckCoverage(const IntrinsicsSolution& solution, const std::vector<TargetView>& views) {
  CoverageCheck out;
  const int w = solution.camera.width, h = solution.camera.height;
  int corner_zone[4] = {0, 0, 0, 0};
  for (const CornerResidual& r : solution.residuals) {
    if (!r.inlier) continue;
    const int zx = std::clamp(static_cast<int>(3 * r.pixel.x() / w), 0, 2);
    const int zy = std::clamp(static_cast<int>(3 * r.pixel.y() / h), 0, 2);
    ++out.zone_counts[zy][zx];
    const bool left = r.pixel.x() < 0.15 * w, right = r.pixel.x() > 0.85 * w;
    const bool top = r.pixel.y() < 0.15 * h, bottom = r.pixel.y() > 0.85 * h;
    if (top && left) ++corner_zone[0];
    if (top && right) ++corner_zone[1];
    if (bottom && left) ++corner_zone[2];
    if (bottom && right) ++corner_zone[3];
  }
  const char* names[4] = {"top-left", "top-right", "bottom-left", "bottom-right"};
  std::string missing;
  for (int i = 0; i < 4; ++i) {
    if (corner_zone[i] == 0) missing += std::string(missing.empty() ? "" : ", ") + names[i];
  }
  if (!missing.empty()) {
    out.image_corners_covered = false;
    out.warnings.push_back("no corners near the image corners (" + missing +
                           "): the distortion there is extrapolated; add views with the target in those corners");
  }
  for (size_t v = 0; v < solution.views.size() && v < views.size(); ++v) {
    if (!solution.views[v].used) continue;
    const Eigen::Vector3d n = solution.views[v].camera_from_target.rotation * Eigen::Vector3d::UnitZ();
    out.max_tilt_deg = std::max(out.max_tilt_deg, std::acos(std::min(1.0, std::abs(n.z()))) * kRadToDeg);
    out.max_tilt_x_deg = std::max(out.max_tilt_x_deg, std::atan2(std::abs(n.y()), std::abs(n.z())) * kRadToDeg);
    out.max_tilt_y_deg = std::max(out.max_tilt_y_deg, std::atan2(std::abs(n.x()), std::abs(n.z())) * kRadToDeg);
  }
  if (out.max_tilt_deg < 25 || out.max_tilt_x_deg < 15 || out.max_tilt_y_deg < 15) {
    out.warnings.push_back("the views lack tilt (largest " + Fmt("%.0f", out.max_tilt_deg) + " deg; about x " +
                           Fmt("%.0f", out.max_tilt_x_deg) + ", about y " + Fmt("%.0f", out.max_tilt_y_deg) +
                           " deg): focal length and principal point are poorly separated; tilt the target "
                           "30-45 deg both ways");
  }
  return out;
}

std::string FormatIntrinsicsSummary(const IntrinsicsSolution& s, const CoverageCheck& coverage,
                                    const ProjectionUncertainty* uncertainty) {
  std::ostringstream o;
  o << "camera intrinsics: " << CameraModelTypeToString(s.camera.type) << ", " << s.camera.width << "x"
    << s.camera.height << ", " << s.num_views_used << " views, " << (s.num_corners - s.num_rejected)
    << " corners used\n";
  o << "  initialisation: " << ZhangMethodToString(s.init_method) << " (fx " << Fmt("%.1f", s.initial_camera.fx)
    << ", fy " << Fmt("%.1f", s.initial_camera.fy) << ")\n";
  o << "  RMS reprojection error: " << Fmt("%.4f", s.rms_px)
    << " px (true RMS of the 2D error over inlier corners; noise level per axis "
    << Fmt("%.4f", s.residual_sigma_px) << " px)\n";
  o << "  parameters (+- 1 sigma" << (s.covariance_ok ? "" : ": not available") << "):\n";
  for (size_t i = 0; i < s.parameters.size(); ++i) {
    char line[160];
    if (s.covariance_ok) {
      std::snprintf(line, sizeof(line), "    %-3s = %14.6f +- %.6f\n", s.parameter_names[i].c_str(), s.parameters[i],
                    s.sigmas[i]);
    } else {
      std::snprintf(line, sizeof(line), "    %-3s = %14.6f\n", s.parameter_names[i].c_str(), s.parameters[i]);
    }
    o << line;
  }
  o << "  per-view RMS (px, true RMS):\n";
  for (const ViewSolution& v : s.views) {
    char line[256];
    if (v.used) {
      std::snprintf(line, sizeof(line), "    %-32s %7.4f  max %7.4f  %3d corners%s\n", v.name.c_str(), v.rms_px,
                    v.max_error_px, v.num_corners - v.num_rejected,
                    v.num_rejected ? (", " + std::to_string(v.num_rejected) + " rejected").c_str() : "");
    } else {
      std::snprintf(line, sizeof(line), "    %-32s dropped: %s\n", v.name.c_str(), v.drop_reason.c_str());
    }
    o << line;
  }
  o << "  outlier rejection: " << s.num_rejected << " of " << s.num_corners << " corners rejected ("
    << Fmt("%.2f", s.num_corners ? 100.0 * s.num_rejected / s.num_corners : 0.0) << " %) in "
    << s.rejection_rounds << " rounds\n";
  if (uncertainty) {
    o << "  projection uncertainty (1 sigma): centre " << Fmt("%.3f", uncertainty->centre_px) << " px, image corners "
      << Fmt("%.3f", uncertainty->corner_px) << " px, max " << Fmt("%.3f", uncertainty->max_px) << " px\n";
  }
  o << "  coverage: corners per image zone (3x3):";
  for (int r = 0; r < 3; ++r) {
    o << (r ? " |" : "");
    for (int c = 0; c < 3; ++c) o << " " << coverage.zone_counts[r][c];
  }
  o << "; largest tilt " << Fmt("%.0f", coverage.max_tilt_deg) << " deg";
  for (const std::string& w : s.warnings) o << "\n  warning: " << w;
  for (const std::string& w : coverage.warnings) o << "\n  warning: " << w;
  return o.str();
}

cv::Mat DrawReprojectionScatter(const IntrinsicsSolution& s, int size_px) {
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
  double extent = 3 * std::max(s.rms_px, 1e-3);
  for (const CornerResidual& r : s.residuals) {
    if (r.inlier) extent = std::max(extent, 1.1 * r.error.cwiseAbs().maxCoeff());
  }
  const double scale = 0.45 * size_px / extent;
  const cv::Point centre(size_px / 2, size_px / 2);
  cv::line(img, {0, centre.y}, {size_px, centre.y}, cv::Scalar(200, 200, 200));
  cv::line(img, {centre.x, 0}, {centre.x, size_px}, cv::Scalar(200, 200, 200));
  auto at = [&](const Eigen::Vector2d& e) {
    return cv::Point(static_cast<int>(std::lround(centre.x + scale * std::clamp(e.x(), -extent, extent))),
                     static_cast<int>(std::lround(centre.y + scale * std::clamp(e.y(), -extent, extent))));
  };
  for (const CornerResidual& r : s.residuals) {
    cv::circle(img, at(r.error), r.inlier ? 2 : 4, r.inlier ? ViewColour(r.view) : cv::Scalar(0, 0, 255),
               r.inlier ? cv::FILLED : 1, cv::LINE_AA);
  }
  cv::circle(img, centre, static_cast<int>(std::lround(scale * s.rms_px)), cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  Text(img, "reprojection errors (px): projected - detected, colour = view, red = rejected", {10, 20});
  Text(img, "circle: RMS " + Fmt("%.4f", s.rms_px) + " px; axes +-" + Fmt("%.3f", extent) + " px", {10, 42});
  return img;
}

cv::Mat DrawPerViewErrors(const IntrinsicsSolution& s, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 60, right = 20, top = 40, bottom = 40;
  const int n = std::max<int>(1, static_cast<int>(s.views.size()));
  double top_value = std::max(1e-3, 1.3 * s.rms_px);
  for (const ViewSolution& v : s.views) top_value = std::max(top_value, 1.1 * v.rms_px);
  const double plot_h = height - top - bottom;
  const double bar_w = static_cast<double>(width - left - right) / n;
  for (int i = 0; i < static_cast<int>(s.views.size()); ++i) {
    const ViewSolution& v = s.views[i];
    const int x0 = left + static_cast<int>(i * bar_w + 0.15 * bar_w);
    const int x1 = left + static_cast<int>((i + 1) * bar_w - 0.15 * bar_w);
    if (!v.used) {
      cv::line(img, {x0, height - bottom}, {x1, height - bottom - 10}, cv::Scalar(0, 0, 255), 2);
      continue;
    }
    const int y = height - bottom - static_cast<int>(plot_h * v.rms_px / top_value);
    cv::rectangle(img, cv::Point(x0, y), cv::Point(std::max(x0 + 1, x1), height - bottom),
                  v.num_rejected ? cv::Scalar(0, 140, 255) : cv::Scalar(180, 120, 40), cv::FILLED);
  }
  const int rms_y = height - bottom - static_cast<int>(plot_h * s.rms_px / top_value);
  cv::line(img, {left, rms_y}, {width - right, rms_y}, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::line(img, {left, top}, {left, height - bottom}, cv::Scalar(0, 0, 0));
  cv::line(img, {left, height - bottom}, {width - right, height - bottom}, cv::Scalar(0, 0, 0));
  for (int k = 0; k <= 4; ++k) {
    const double value = top_value * k / 4;
    const int y = height - bottom - static_cast<int>(plot_h * k / 4);
    Text(img, Fmt("%.3f", value), {5, y + 4}, 0.4);
  }
  Text(img, "per-view RMS (px, true RMS over inlier corners); line: overall " + Fmt("%.4f", s.rms_px) +
                " px; orange: view had rejected corners; red tick: view dropped",
       {10, 20}, 0.45);
  Text(img, "views in input order (" + std::to_string(s.views.size()) + ")", {left, height - 12}, 0.45);
  return img;
}

cv::Mat DrawCoverage(const IntrinsicsSolution& s, const std::vector<TargetView>& views) {
  const int w = s.camera.width, h = s.camera.height;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int k = 1; k < 3; ++k) {
    cv::line(img, {k * w / 3, 0}, {k * w / 3, h}, cv::Scalar(200, 200, 200));
    cv::line(img, {0, k * h / 3}, {w, k * h / 3}, cv::Scalar(200, 200, 200));
  }
  const cv::Rect zones[4] = {cv::Rect(0, 0, int(0.15 * w), int(0.15 * h)),
                             cv::Rect(int(0.85 * w), 0, w - int(0.85 * w), int(0.15 * h)),
                             cv::Rect(0, int(0.85 * h), int(0.15 * w), h - int(0.85 * h)),
                             cv::Rect(int(0.85 * w), int(0.85 * h), w - int(0.85 * w), h - int(0.85 * h))};
  for (const cv::Rect& z : zones) cv::rectangle(img, z, cv::Scalar(0, 160, 0), 1);
  const int radius = std::max(2, w / 400);
  for (const CornerResidual& r : s.residuals) {
    const cv::Point p(static_cast<int>(std::lround(r.pixel.x())), static_cast<int>(std::lround(r.pixel.y())));
    cv::circle(img, p, radius, r.inlier ? ViewColour(r.view) : cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
  }
  const CoverageCheck c = CheckCoverage(s, views);
  const double font = std::max(0.5, w / 1800.0);
  for (int zy = 0; zy < 3; ++zy) {
    for (int zx = 0; zx < 3; ++zx) {
      Text(img, std::to_string(c.zone_counts[zy][zx]), {zx * w / 3 + 8, zy * h / 3 + int(30 * font)}, font,
           cv::Scalar(80, 80, 80));
    }
  }
  Text(img, "corner coverage: " + std::to_string(s.num_corners) + " corners, green boxes: image corner zones" +
                (c.image_corners_covered ? "" : " (some empty!)"),
       {10, h - 12}, font);
  return img;
}

cv::Mat DrawUndistorted(const cv::Mat& image, const CameraModel& camera) {
  ORG_CHECK(!image.empty()) << "empty image";
  cv::Mat map_x(image.rows, image.cols, CV_32FC1), map_y(image.rows, image.cols, CV_32FC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const Eigen::Vector2d d = camera.DistortPixel(Eigen::Vector2d(u, v));
      map_x.at<float>(v, u) = static_cast<float>(d.x());
      map_y.at<float>(v, u) = static_cast<float>(d.y());
    }
  }
  cv::Mat undistorted;
  cv::remap(image, undistorted, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::Mat a, b;
  if (image.channels() == 1) {
    cv::cvtColor(image, a, cv::COLOR_GRAY2BGR);
    cv::cvtColor(undistorted, b, cv::COLOR_GRAY2BGR);
  } else {
    a = image.clone();
    b = undistorted;
  }
  const double font = std::max(0.6, image.cols / 1400.0);
  Text(a, "input", {10, int(30 * font)}, font, cv::Scalar(0, 0, 255));
  Text(b, "undistorted (same K): straight lines should look straight", {10, int(30 * font)}, font,
       cv::Scalar(0, 0, 255));
  cv::Mat out;
  cv::hconcat(a, b, out);
  return out;
}

std::vector<std::filesystem::path> WriteIntrinsicsReport(const std::filesystem::path& dir,
                                                         const IntrinsicsSolution& solution,
                                                         const std::vector<TargetView>& views,
                                                         const cv::Mat& example,
                                                         const ProjectionUncertainty* uncertainty) {
  std::vector<std::filesystem::path> files;
  auto write = [&](const std::string& name, const cv::Mat& img) {
    const std::filesystem::path p = dir / name;
    WriteImageAtomic(p, img);
    files.push_back(p);
  };
  write("reprojection_errors.png", DrawReprojectionScatter(solution));
  write("per_view_errors.png", DrawPerViewErrors(solution));
  write("coverage.png", DrawCoverage(solution, views));
  if (!example.empty()) write("undistorted.png", DrawUndistorted(example, solution.camera));
  if (uncertainty) {
    write("uncertainty.png", DrawProjectionUncertainty(*uncertainty, solution.camera.width, solution.camera.height));
  }
  return files;
}

}  // namespace org::calib
