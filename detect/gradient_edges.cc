#include "detect/gradient_edges.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/edge_fragments.h"
#include "detect/scratch_pool.h"

namespace org::detect {
namespace {

// 3-channel float image with each channel spanning about [0, 1], in *out
// (`bgr_f` is scratch).
void ToWorkingColour(const cv::Mat& bgr, bool lab, cv::Mat* bgr_f, cv::Mat* out) {
  if (!lab) {
    bgr.convertTo(*out, CV_32F, 1.0 / 255.0);
    return;
  }
  bgr.convertTo(*bgr_f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(*bgr_f, *out, cv::COLOR_BGR2Lab);  // L in [0, 100], a, b in about [-127, 127]
  // L/100; a and b over 200 keep saturated colour edges comparable to lightness edges.
  cv::multiply(*out, cv::Scalar(0.01, 1.0 / 200.0, 1.0 / 200.0), *out);
}

// One scale's images; reused from frame to frame (see Scratch).
struct ScaleGradient {
  cv::Mat smooth, gx, gy;  // scratch
  cv::Mat magnitude;       // scale-normalised, max over channels
  cv::Mat tensor;          // CV_32FC3: m^2 (cos 2t, sin 2t, 1) of the chosen channel's direction t
};

// The per-frame images of DenseStrength, leased from a pool so that a stream
// of frames maps no fresh pages (~30 MB at 640 x 360; scratch_pool.h).
struct Scratch {
  cv::Mat bgr_f, colour, sum, tensor;
  std::vector<ScaleGradient> scales;
};

ScratchPool<Scratch>& ScratchImages() {
  static ScratchPool<Scratch> pool;
  return pool;
}

// Scale-normalised max-over-channels gradient at one scale, into *out.
void GradientAtScale(const cv::Mat& colour, double sigma, ScaleGradient* out) {
  const int k = 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  cv::GaussianBlur(colour, out->smooth, cv::Size(k, k), sigma, sigma, cv::BORDER_REFLECT);
  cv::Sobel(out->smooth, out->gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REFLECT);
  cv::Sobel(out->smooth, out->gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REFLECT);
  out->magnitude.create(colour.size(), CV_32F);
  out->tensor.create(colour.size(), CV_32FC3);
  const float norm = static_cast<float>(std::sqrt(2.0 * CV_PI) * sigma);
  const int channels = colour.channels();
  for (int y = 0; y < colour.rows; ++y) {
    const float* px = out->gx.ptr<float>(y);
    const float* py = out->gy.ptr<float>(y);
    float* m = out->magnitude.ptr<float>(y);
    cv::Vec3f* t = out->tensor.ptr<cv::Vec3f>(y);
    for (int x = 0; x < colour.cols; ++x) {
      float best = 0.f, bx = 0.f, by = 0.f;
      for (int c = 0; c < channels; ++c) {
        const float a = px[x * channels + c], b = py[x * channels + c];
        if (a * a + b * b > best) {
          best = a * a + b * b;
          bx = a;
          by = b;
        }
      }
      m[x] = std::sqrt(best) * norm;
      const float n2 = norm * norm;
      // Doubled angle: opposite gradient signs (light-dark, dark-light) agree.
      t[x] = cv::Vec3f((bx * bx - by * by) * n2, 2.f * bx * by * n2, best * n2);
    }
  }
}

// Thin edges only: the one-pixel image border carries no reliable normal;
// edges at most min_strength are dropped.
void ZeroBorderAndWeak(cv::Mat* strength, float min_strength) {
  cv::Mat& s = *strength;
  s.row(0).setTo(0);
  s.row(s.rows - 1).setTo(0);
  s.col(0).setTo(0);
  s.col(s.cols - 1).setTo(0);
  cv::threshold(s, s, min_strength, 0.0, cv::THRESH_TOZERO);
}

}  // namespace

GradientEdgeDetector::GradientEdgeDetector(GradientEdgeOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("gradient edge options: " + why);
}

cv::Mat GradientEdgeDetector::DenseStrength(const cv::Mat& bgr, cv::Mat* normal, float normal_above) const {
  ORG_CHECK(bgr.type() == CV_8UC3) << "edge detection needs an 8-bit BGR image, got type " << bgr.type();
  ORG_CHECK(bgr.rows >= 3 && bgr.cols >= 3) << "edge detection needs at least 3x3 pixels";
  ScratchPool<Scratch>::Lease scratch = ScratchImages().Acquire();
  ToWorkingColour(bgr, options_.lab, &scratch->bgr_f, &scratch->colour);
  const cv::Mat& colour = scratch->colour;
  std::vector<ScaleGradient>& scales = scratch->scales;
  scales.resize(options_.sigmas.size());
  // Coarsest scale (longest blur) first: on two cores it then runs beside
  // the finer two rather than after them.
  const int n = static_cast<int>(scales.size());
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const int k = n - 1 - i;
      GradientAtScale(colour, options_.sigmas[k], &scales[k]);
    }
  }, n);
  cv::Mat& sum = scratch->sum;
  cv::Mat& tensor = scratch->tensor;
  sum.create(bgr.size(), CV_32F);
  tensor.create(bgr.size(), CV_32FC3);
  sum.setTo(0);
  tensor.setTo(cv::Scalar::all(0));
  for (const ScaleGradient& g : scales) {
    sum += g.magnitude;
    tensor += g.tensor;
  }
  sum *= -1.0 / (scales.size() * options_.saturation);
  cv::Mat strength;  // returned: a fresh image
  cv::exp(sum, strength);
  strength = 1.0 - strength;
  if (normal) {
    normal->create(bgr.size(), CV_32F);
    for (int y = 0; y < bgr.rows; ++y) {
      const cv::Vec3f* t = tensor.ptr<cv::Vec3f>(y);
      const float* e = strength.ptr<float>(y);
      float* o = normal->ptr<float>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        if (!(e[x] > normal_above)) {
          o[x] = 0.f;
          continue;
        }
        float a = 0.5f * std::atan2(t[x][1], t[x][0]);
        if (a < 0.f) a += static_cast<float>(CV_PI);
        o[x] = a;
      }
    }
  }
  return strength;
}

EdgeMap GradientEdgeDetector::Detect(const cv::Mat& bgr) const {
  // Speed: pixels at most min_strength end as 0 whatever NMS says, so
  // neither the normal nor the test is computed there; with NMS along the
  // gradient, the orientation is needed at the thin edges only.
  const float min_strength = static_cast<float>(options_.min_strength);
  const float margin = static_cast<float>(options_.nms_margin);
  EdgeMap edges;
  if (options_.nms_along_gradient) {
    cv::Mat gradient_normal;
    const cv::Mat dense = DenseStrength(bgr, &gradient_normal, min_strength);
    edges.strength = SuppressNonMaxima(dense, gradient_normal, options_.nms_radius, margin, min_strength);
    ZeroBorderAndWeak(&edges.strength, min_strength);
    edges.orientation = ComputeEdgeOrientation(dense, edges.strength);
    edges.soft = dense;
  } else {
    const cv::Mat dense = DenseStrength(bgr);
    edges.orientation = ComputeEdgeOrientation(dense);
    edges.strength = SuppressNonMaxima(dense, edges.orientation, options_.nms_radius, margin, min_strength);
    ZeroBorderAndWeak(&edges.strength, min_strength);
    edges.soft = dense;
  }
  if (options_.aggregation == EdgeAggregation::kFragments) {
    BlendWithFragmentMeans(&edges.strength, static_cast<float>(options_.min_strength),
                           static_cast<float>(options_.fragment_weight));
  }
  return edges;
}

}  // namespace org::detect
