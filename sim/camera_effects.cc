#include "sim/camera_effects.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "sim/sampling.h"

namespace org::sim {

namespace {

void CheckLinear(const cv::Mat* linear) {
  ORG_CHECK(linear != nullptr && linear->type() == CV_32FC3) << "expected a CV_32FC3 linear RGB image";
}

// Runs f(y, row pointer) over the rows in parallel.
template <typename F>
void ForRows(cv::Mat* image, F&& f) {
  tbb::parallel_for(tbb::blocked_range<int>(0, image->rows), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) f(y, image->ptr<cv::Vec3f>(y));
  });
}

}  // namespace

cv::Mat DiscKernel(double radius_px) {
  ORG_CHECK(radius_px > 0 && radius_px <= 64) << "defocus radius must be in (0, 64] px, got " << radius_px;
  const int half = static_cast<int>(std::ceil(radius_px));
  const int k = 2 * half + 1, sub = 4;
  cv::Mat kernel(k, k, CV_32F, cv::Scalar(0));
  const double r2 = radius_px * radius_px;
  double sum = 0;
  for (int y = 0; y < k; ++y) {
    for (int x = 0; x < k; ++x) {
      int inside = 0;
      for (int sy = 0; sy < sub; ++sy) {
        for (int sx = 0; sx < sub; ++sx) {
          const double dx = x - half - 0.5 + (sx + 0.5) / sub, dy = y - half - 0.5 + (sy + 0.5) / sub;
          inside += dx * dx + dy * dy <= r2;
        }
      }
      kernel.at<float>(y, x) = static_cast<float>(inside) / (sub * sub);
      sum += kernel.at<float>(y, x);
    }
  }
  // A disc within the centre cell (r <= 0.5) covers no sub-sample: all its
  // light stays in that pixel.
  if (sum == 0) {
    kernel.at<float>(half, half) = 1.0f;
    sum = 1.0;
  }
  kernel /= sum;
  return kernel;
}

void ApplyDefocus(double radius_px, cv::Mat* linear) {
  CheckLinear(linear);
  if (!(radius_px > 0.5)) return;  // the disc stays within the pixel
  cv::filter2D(linear->clone(), *linear, -1, DiscKernel(radius_px), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

float VignettingGain(const Eigen::Vector2d& p, const Eigen::Vector2d& centre, double corner_distance, double strength) {
  const double r = (p - centre).norm() / corner_distance;
  return static_cast<float>(1.0 - strength * r * r);
}

double FarthestCornerDistance(const Eigen::Vector2d& centre, int width, int height) {
  double d = 0;
  for (const double x : {0.0, width - 1.0}) {
    for (const double y : {0.0, height - 1.0}) d = std::max(d, (Eigen::Vector2d(x, y) - centre).norm());
  }
  return d;
}

void ApplyVignetting(double strength, const Eigen::Vector2d& centre, cv::Mat* linear) {
  CheckLinear(linear);
  ORG_CHECK(strength >= 0 && strength < 1) << "vignetting must be in [0, 1), got " << strength;
  if (strength == 0 || linear->empty()) return;
  const double corner = std::max(1e-9, FarthestCornerDistance(centre, linear->cols, linear->rows));
  ForRows(linear, [&](int y, cv::Vec3f* row) {
    for (int x = 0; x < linear->cols; ++x) row[x] *= VignettingGain(Eigen::Vector2d(x, y), centre, corner, strength);
  });
}

void ApplyWhiteBalance(const Eigen::Vector3f& gains_rgb, cv::Mat* linear) {
  CheckLinear(linear);
  ORG_CHECK((gains_rgb.array() > 0).all()) << "white balance gains must be > 0";
  if (gains_rgb == Eigen::Vector3f::Ones()) return;
  const cv::Vec3f g(gains_rgb.x(), gains_rgb.y(), gains_rgb.z());
  ForRows(linear, [&](int, cv::Vec3f* row) {
    for (int x = 0; x < linear->cols; ++x) row[x] = row[x].mul(g);
  });
}

void AddShotNoise(double k, uint64_t seed, cv::Mat* linear) {
  CheckLinear(linear);
  ORG_CHECK(k >= 0) << "shot noise must be >= 0, got " << k;
  if (k == 0) return;
  ForRows(linear, [&](int y, cv::Vec3f* row) {
    for (int x = 0; x < linear->cols; ++x) {
      uint64_t bits = HashMix(seed, static_cast<uint64_t>(x), static_cast<uint64_t>(y), 0x5407ULL);
      for (int c = 0; c < 3; ++c) {
        const float v = row[x][c];
        row[x][c] = v + static_cast<float>(std::sqrt(k * std::max(0.0f, v)) * NormalFromBits(bits));
        bits = HashNext(bits);
      }
    }
  });
}

cv::Mat JpegRoundTrip(const cv::Mat& image, int quality) {
  ORG_CHECK(quality >= 1 && quality <= 100) << "JPEG quality must be in 1..100, got " << quality;
  ORG_CHECK(!image.empty() && image.depth() == CV_8U) << "JPEG round trip needs an 8-bit image";
  std::vector<uchar> buffer;
  ORG_CHECK(cv::imencode(".jpg", image, buffer, {cv::IMWRITE_JPEG_QUALITY, quality})) << "JPEG encoding failed";
  cv::Mat out = cv::imdecode(buffer, image.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  ORG_CHECK(!out.empty() && out.size() == image.size()) << "JPEG decoding failed";
  return out;
}

}  // namespace org::sim
