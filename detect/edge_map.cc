#include "detect/edge_map.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/gradient_edges.h"
#include "detect/structured_edges.h"
#include "detect/triangle_filter.h"

namespace org::detect {

bool GradientEdgeOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (sigmas.empty()) out << "gradient.sigmas must not be empty; ";
  for (double s : sigmas) {
    if (!(s > 0.0 && s < 64.0)) out << "gradient.sigmas must lie in (0, 64), got " << s << "; ";
  }
  if (!(saturation > 0.0)) out << "gradient.saturation must be > 0, got " << saturation << "; ";
  if (nms_radius < 1 || nms_radius > 5) out << "gradient.nms_radius must be 1..5, got " << nms_radius << "; ";
  if (!(nms_margin >= 1.0 && nms_margin < 2.0)) out << "gradient.nms_margin must be in [1, 2), got " << nms_margin << "; ";
  if (!(min_strength >= 0.0 && min_strength < 1.0)) out << "gradient.min_strength must be in [0, 1), got " << min_strength << "; ";
  if (!(fragment_weight >= 0.0 && fragment_weight <= 1.0)) out << "gradient.fragment_weight must be in [0, 1], got " << fragment_weight << "; ";
  if (why) *why = out.str();
  return out.str().empty();
}

bool EdgeOptions::Check(std::string* why) const {
  std::string reason;
  bool ok = true;
  if (!(forest_gain > 0.f && forest_gain < 100.f)) {
    reason = "forest_gain must be in (0, 100)";
    ok = false;
  } else if (method == EdgeMethod::kStructuredForest && model_path.empty()) {
    reason = "edge method structured-forest needs a model file (model_path / --edge-model)";
    ok = false;
  } else if (method == EdgeMethod::kGradient) {
    ok = gradient.Check(&reason);
  }
  if (why) *why = reason;
  return ok;
}

std::string EdgeMethodName(EdgeMethod method) {
  switch (method) {
    case EdgeMethod::kGradient: return "gradient";
    case EdgeMethod::kStructuredForest: return "structured-forest";
  }
  return "unknown";
}

std::unique_ptr<EdgeDetector> CreateEdgeDetector(const EdgeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("edge options: " + why);
  if (options.method == EdgeMethod::kStructuredForest) {
    StructuredEdgeDetectorOptions forest;
    forest.gain = options.forest_gain;
    if (!options.full_border_votes) forest.borders = ForestBorders::None();
    return std::make_unique<StructuredEdgeDetector>(options.model_path, forest);
  }
  return std::make_unique<GradientEdgeDetector>(options.gradient);
}

namespace {

// Central differences (Matlab's gradient: one-sided at the borders).
void CentralGradient(const cv::Mat& f, cv::Mat* gx, cv::Mat* gy) {
  const int rows = f.rows, cols = f.cols;
  gx->create(rows, cols, CV_32F);
  gy->create(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    const float* row = f.ptr<float>(y);
    const float* up = f.ptr<float>(std::max(0, y - 1));
    const float* down = f.ptr<float>(std::min(rows - 1, y + 1));
    const float ydiv = (y == 0 || y == rows - 1) ? 1.f : 0.5f;
    float* ox = gx->ptr<float>(y);
    float* oy = gy->ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const int xl = std::max(0, x - 1), xr = std::min(cols - 1, x + 1);
      const float xdiv = (xr - xl) == 2 ? 0.5f : 1.f;
      ox[x] = cols > 1 ? (row[xr] - row[xl]) * xdiv : 0.f;
      oy[x] = rows > 1 ? (down[x] - up[x]) * ydiv : 0.f;
    }
  }
}

inline float Bilinear(const cv::Mat& m, float x, float y) {
  x = std::clamp(x, 0.f, static_cast<float>(m.cols - 1) - 1e-3f);
  y = std::clamp(y, 0.f, static_cast<float>(m.rows - 1) - 1e-3f);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, m.cols - 1), y1 = std::min(y0 + 1, m.rows - 1);
  const float fx = x - x0, fy = y - y0;
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y1);
  return (r0[x0] * (1 - fx) + r0[x1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x1] * fx) * fy;
}

}  // namespace

cv::Mat ComputeEdgeOrientation(const cv::Mat& strength, const cv::Mat& where) {
  ORG_CHECK(strength.type() == CV_32FC1) << "edge strength must be CV_32F";
  ORG_CHECK(where.empty() || (where.type() == CV_32FC1 && where.size() == strength.size()))
      << "orientation mask must be CV_32F of the strength's size";
  cv::Mat smooth = TriangleSmooth(strength, 4, cv::BORDER_REFLECT);
  cv::Mat ox, oy, oxx, unused, oxy, oyy;
  CentralGradient(smooth, &ox, &oy);
  CentralGradient(ox, &oxx, &unused);
  CentralGradient(oy, &oxy, &oyy);
  cv::Mat orientation(strength.size(), CV_32F, cv::Scalar(0));
  const float pi = static_cast<float>(CV_PI);
  for (int y = 0; y < strength.rows; ++y) {
    const float* pxx = oxx.ptr<float>(y);
    const float* pxy = oxy.ptr<float>(y);
    const float* pyy = oyy.ptr<float>(y);
    const float* mask = where.empty() ? nullptr : where.ptr<float>(y);
    float* o = orientation.ptr<float>(y);
    for (int x = 0; x < strength.cols; ++x) {
      if (mask && !(mask[x] > 0.f)) continue;
      const float sign = -pxy[x] < 0.f ? -1.f : 1.f;
      float a = std::atan(pyy[x] * sign / (pxx[x] + 1e-5f));
      a = std::fmod(a, pi);
      if (a < 0.f) a += pi;
      if (a >= pi) a -= pi;
      o[x] = a;
    }
  }
  return orientation;
}

cv::Mat SuppressNonMaxima(const cv::Mat& strength, const cv::Mat& orientation, int radius, float margin,
                          float min_strength) {
  ORG_CHECK(strength.type() == CV_32FC1 && orientation.type() == CV_32FC1) << "NMS needs CV_32F inputs";
  ORG_CHECK(strength.size() == orientation.size()) << "NMS: strength and orientation sizes differ";
  cv::Mat out(strength.size(), CV_32F);
  cv::parallel_for_(cv::Range(0, strength.rows), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      const float* e = strength.ptr<float>(y);
      const float* o = orientation.ptr<float>(y);
      float* dst = out.ptr<float>(y);
      for (int x = 0; x < strength.cols; ++x) {
        const float v = e[x];
        dst[x] = v;
        if (v <= 0.f) continue;
        if (v <= min_strength) {
          dst[x] = 0.f;
          continue;
        }
        const float c = std::cos(o[x]), s = std::sin(o[x]);
        for (int d = -radius; d <= radius; ++d) {
          if (d == 0) continue;
          // Exact ties (a step edge between two pixels) keep only the pixel on the + side.
          const float other = Bilinear(strength, x + d * c, y + d * s);
          if (d < 0 ? v * margin <= other : v * margin < other) {
            dst[x] = 0.f;
            break;
          }
        }
      }
    }
  });
  return out;
}

}  // namespace org::detect
