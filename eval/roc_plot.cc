#include "eval/roc_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::eval {
namespace {

const cv::Scalar kPalette[] = {{200, 90, 20}, {40, 40, 220}, {40, 160, 40}, {160, 40, 160},
                               {20, 140, 230}, {140, 140, 20}, {90, 90, 90}, {200, 160, 240}};

std::string FormatTick(double v, double step) {
  char buf[32];
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

void DashedLine(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& color, int thickness, double dash = 8) {
  const double length = cv::norm(b - a);
  if (length < 1e-9) return;
  const cv::Point2d dir = (b - a) / length;
  for (double s = 0; s < length; s += 2 * dash) {
    const cv::Point2d p = a + dir * s, q = a + dir * std::min(length, s + dash);
    cv::line(img, p, q, color, thickness, cv::LINE_AA);
  }
}

}  // namespace

bool RocPlotOptions::Check(std::string* why) const {
  if (width < 200 || height < 150) *why = "plot must be at least 200 x 150 px";
  else if (x_max < 0 || x_max > 1) *why = "x_max must be in [0, 1] (0 = automatic)";
  else if (y_min < 0 || y_min >= 1) *why = "y_min must be in [0, 1)";
  else return true;
  return false;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  ORG_CHECK(hi > lo && target > 0) << "tick range";
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (long k = std::lround(std::ceil(lo / step - 1e-9)); k * step <= hi + step * 1e-6; ++k) {
    ticks.push_back(k == 0 ? 0.0 : k * step);
  }
  return ticks;
}

cv::Mat DrawRocPlot(const std::vector<RocSeries>& series, const RocPlotOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("ROC plot options: " + why);
  cv::Mat img(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 90, right = 30, top = 50, bottom = 70;
  const cv::Rect area(left, top, options.width - left - right, options.height - top - bottom);

  double x_max = options.x_max;
  if (x_max <= 0) {
    for (const RocSeries& s : series)
      for (const RocPoint& p : s.curve.points) x_max = std::max(x_max, p.fpr);
    x_max = std::max(x_max, 2.5 * options.target_fpr);
    x_max = std::min(1.0, x_max * 1.05);
    if (x_max <= 0) x_max = 1.0;
  }
  const double y_min = options.y_min, y_max = 1.0;
  auto to_px = [&](double fpr, double tpr) {
    return cv::Point2d(area.x + area.width * std::clamp(fpr / x_max, 0.0, 1.0),
                       area.y + area.height * (1.0 - std::clamp((tpr - y_min) / (y_max - y_min), 0.0, 1.0)));
  };

  // Grid, ticks and labels.
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const std::vector<double> xt = NiceTicks(0, x_max, 6), yt = NiceTicks(y_min, y_max, 5);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : x_max, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double v : xt) {
    const cv::Point2d p = to_px(v, y_min);
    cv::line(img, cv::Point2d(p.x, area.y), p, cv::Scalar(225, 225, 225), 1);
    cv::line(img, p, p + cv::Point2d(0, 6), cv::Scalar(0, 0, 0), 1);
    const std::string label = FormatTick(v, xstep);
    const cv::Size ts = cv::getTextSize(label, font, 0.5, 1, nullptr);
    cv::putText(img, label, p + cv::Point2d(-ts.width / 2.0, 24), font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (double v : yt) {
    const cv::Point2d p = to_px(0, v);
    cv::line(img, p, cv::Point2d(area.x + area.width, p.y), cv::Scalar(225, 225, 225), 1);
    cv::line(img, p, p - cv::Point2d(6, 0), cv::Scalar(0, 0, 0), 1);
    const std::string label = FormatTick(v, ystep);
    const cv::Size ts = cv::getTextSize(label, font, 0.5, 1, nullptr);
    cv::putText(img, label, p + cv::Point2d(-ts.width - 10, 5), font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, cv::Scalar(0, 0, 0), 1);
  {
    const cv::Size ts = cv::getTextSize(options.x_label, font, 0.6, 1, nullptr);
    cv::putText(img, options.x_label, cv::Point(area.x + (area.width - ts.width) / 2, options.height - 18), font, 0.6,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    // Y label: drawn horizontally in a strip, then rotated.
    const cv::Size ys = cv::getTextSize(options.y_label, font, 0.6, 1, nullptr);
    cv::Mat strip(ys.height + 10, ys.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(strip, options.y_label, cv::Point(2, ys.height + 3), font, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = std::max(0, area.y + (area.height - strip.rows) / 2);
    if (y0 + strip.rows <= img.rows && strip.cols + 8 <= left) strip.copyTo(img(cv::Rect(8, y0, strip.cols, strip.rows)));
    const cv::Size tt = cv::getTextSize(options.title, font, 0.7, 2, nullptr);
    cv::putText(img, options.title, cv::Point((options.width - tt.width) / 2, 32), font, 0.7, cv::Scalar(0, 0, 0), 2,
                cv::LINE_AA);
  }
  if (options.target_fpr > 0 && options.target_fpr < x_max) {
    DashedLine(img, to_px(options.target_fpr, y_min), to_px(options.target_fpr, y_max), cv::Scalar(150, 150, 150), 1, 5);
    cv::putText(img, "FPR " + FormatTick(options.target_fpr * 100, 1) + "%",
                to_px(options.target_fpr, y_min) + cv::Point2d(4, -8), font, 0.45, cv::Scalar(120, 120, 120), 1,
                cv::LINE_AA);
  }

  // Curves (sorted by FPR so the polyline is monotone) and operating points.
  std::vector<std::pair<std::string, cv::Scalar>> legend_rows;
  for (size_t i = 0; i < series.size(); ++i) {
    const RocSeries& s = series[i];
    const cv::Scalar color = s.color.value_or(kPalette[i % std::size(kPalette)]);
    std::vector<cv::Point2d> pts;
    for (const RocPoint& p : s.curve.points) pts.push_back(to_px(p.fpr, p.tpr));
    std::sort(pts.begin(), pts.end(), [](const cv::Point2d& a, const cv::Point2d& b) {
      return a.x < b.x || (a.x == b.x && a.y > b.y);
    });
    for (size_t j = 1; j < pts.size(); ++j) {
      if (s.dashed) {
        DashedLine(img, pts[j - 1], pts[j], color, 2, 6);
      } else {
        cv::line(img, pts[j - 1], pts[j], color, 2, cv::LINE_AA);
      }
    }
    std::string legend = s.name;
    if (s.operating_index && *s.operating_index < s.curve.points.size()) {
      const RocPoint& op = s.curve.points[*s.operating_index];
      const cv::Point2d c = to_px(op.fpr, op.tpr);
      cv::circle(img, c, 6, color, 2, cv::LINE_AA);
      cv::drawMarker(img, c, color, cv::MARKER_CROSS, 10, 1, cv::LINE_AA);
      char buf[160];
      std::snprintf(buf, sizeof(buf), ": TPR %.1f%% @ FPR %.2f%%, ITPR %.1f%%, MIFP %.2f", 100 * op.tpr, 100 * op.fpr,
                    100 * op.itpr, op.mifp);
      legend += buf;
    }
    legend_rows.emplace_back(legend, color);
  }
  // Legend in the lower right corner (ROC curves keep to the upper left).
  if (!legend_rows.empty()) {
    int text_width = 0;
    for (const auto& row : legend_rows) text_width = std::max(text_width, cv::getTextSize(row.first, font, 0.45, 1, nullptr).width);
    const int row_h = 22, box_w = text_width + 60, box_h = row_h * static_cast<int>(legend_rows.size()) + 10;
    const cv::Rect box(std::max(area.x + 2, area.x + area.width - box_w - 10), area.y + area.height - box_h - 10, box_w, box_h);
    cv::rectangle(img, box, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
    for (size_t i = 0; i < legend_rows.size(); ++i) {
      const cv::Point start(box.x + 10, box.y + 16 + row_h * static_cast<int>(i));
      if (series[i].dashed) {
        DashedLine(img, start, start + cv::Point(30, 0), legend_rows[i].second, 2, 6);
      } else {
        cv::line(img, start, start + cv::Point(30, 0), legend_rows[i].second, 2, cv::LINE_AA);
      }
      cv::putText(img, legend_rows[i].first, start + cv::Point(38, 5), font, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
    }
  }
  return img;
}

}  // namespace org::eval
