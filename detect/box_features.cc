#include "detect/box_features.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/scratch_pool.h"

namespace org::detect {
namespace {

// Upper edges of the ucm level bins (reference_notes item 6); pixels <= 0.01 ignored.
constexpr std::array<float, 11> kUcmLevelEdges = {0.01f, 0.0114f, 0.0155f, 0.024f, 0.043f, 0.08f,
                                                  0.154f, 0.27f, 0.38f, 0.55f, 1.0f};
constexpr int kUcmLevels = 10;

// Scratch images of one frame, leased from a pool (scratch_pool.h).
struct FeatureScratch {
  cv::Mat bgr_f, hsv;
  std::vector<cv::Mat> channels;
  std::array<cv::Mat, 3> sum, sqsum;          // CV_64F integrals of H, S, V and their squares
  std::array<std::vector<uint16_t>, 3> hist;  // per channel: (H + 1) x (W + 1) x 16 bin counts mod 2^16
  int stride = 0;                             // W + 1
};

ScratchPool<FeatureScratch>& FeatureScratchPool() {
  static ScratchPool<FeatureScratch> pool;
  return pool;
}

// Integral image of the 16 bin indicators of one channel (values in [0, 1]),
// in uint16 arithmetic (wraps modulo 2^16; differences of four corners are
// exact for rectangles of fewer than 2^16 pixels).
void BuildBinIntegral(const cv::Mat& channel, std::vector<uint16_t>* data) {
  constexpr int B = kColourHistogramBins;
  const int stride = channel.cols + 1;
  data->resize(static_cast<size_t>(channel.rows + 1) * stride * B);
  std::fill(data->begin(), data->begin() + static_cast<size_t>(stride) * B, uint16_t{0});
  for (int r = 0; r < channel.rows; ++r) {
    const float* v = channel.ptr<float>(r);
    const uint16_t* above = data->data() + static_cast<size_t>(r) * stride * B;
    uint16_t* out = data->data() + static_cast<size_t>(r + 1) * stride * B;
    std::fill(out, out + B, uint16_t{0});
    uint16_t acc[B] = {};
    for (int c = 0; c < channel.cols; ++c) {
      ++acc[std::clamp(static_cast<int>(v[c] * B), 0, B - 1)];
      above += B;
      out += B;
      for (int k = 0; k < B; ++k) out[k] = static_cast<uint16_t>(above[k] + acc[k]);
    }
  }
}

}  // namespace

const std::array<std::string, kNumBoxFeatures>& BoxFeatureNames() {
  static const std::array<std::string, kNumBoxFeatures> names = {
      "max_edge",       "edge_level_share", "centre_edge_mean", "box_edge_mean", "area",
      "aspect_ratio",   "centre_x",         "centre_y",         "width",         "height",
      "objectness",     "hue_std",          "saturation_std",   "value_std",     "hue_contrast",
      "saturation_contrast", "value_contrast", "homography_error", "deviation_angle", "floor_distance",
      "floor_bearing",  "metric_width",     "metric_height",    "parallax_height"};
  return names;
}

std::string BoxFeatureNamesOf(const std::vector<int>& indices) {
  std::string names;
  for (int i : indices) names += (names.empty() ? "" : ",") + BoxFeatureNames().at(i);
  return names;
}

cv::Rect ToPixelRect(const cv::Rect2f& box, cv::Size size) {
  const int x0 = std::clamp(static_cast<int>(std::lround(box.x)), 0, size.width);
  const int y0 = std::clamp(static_cast<int>(std::lround(box.y)), 0, size.height);
  const int x1 = std::clamp(static_cast<int>(std::lround(box.x + box.width)), 0, size.width);
  const int y1 = std::clamp(static_cast<int>(std::lround(box.y + box.height)), 0, size.height);
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
}

struct BoxFeatureExtractor::Buffers {
  ScratchPool<FeatureScratch>::Lease lease = FeatureScratchPool().Acquire();
};

BoxFeatureExtractor::BoxFeatureExtractor(const cv::Mat& bgr, const cv::Mat& ucm)
    : size_(bgr.size()), buffers_(std::make_shared<Buffers>()), edges_(bgr.rows) {
  ORG_CHECK(bgr.type() == CV_8UC3) << "box features need an 8-bit BGR image";
  ORG_CHECK(ucm.type() == CV_32F && ucm.size() == bgr.size()) << "ucm must be CV_32F of the image size";
  FeatureScratch& s = *buffers_->lease;

  // HSV in [0, 1]; then, in parallel: per channel its moments' integrals
  // and its bin integral, and the edge pixels.
  bgr.convertTo(s.bgr_f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(s.bgr_f, s.hsv, cv::COLOR_BGR2HSV);
  cv::split(s.hsv, s.channels);
  s.channels[0] *= 1.0 / 360.0;
  s.stride = bgr.cols + 1;
  cv::parallel_for_(cv::Range(0, 7), [&](const cv::Range& range) {
    for (int task = range.start; task < range.end; ++task) {
      if (task < 3) {
        cv::integral(s.channels[task], s.sum[task], s.sqsum[task], CV_64F, CV_64F);
      } else if (task < 6) {
        BuildBinIntegral(s.channels[task - 3], &s.hist[task - 3]);
      } else {
        CollectEdgePixels(ucm);
      }
    }
  }, 7);
}

// Edge pixels with their level bin (-1 = not counted, ucm <= 0.01).
void BoxFeatureExtractor::CollectEdgePixels(const cv::Mat& ucm) {
  for (int r = 0; r < ucm.rows; ++r) {
    const float* u = ucm.ptr<float>(r);
    for (int c = 0; c < ucm.cols; ++c) {
      if (!(u[c] > 0.f)) continue;
      int8_t level = -1;
      if (u[c] > kUcmLevelEdges[0]) {
        int b = 0;
        while (b < kUcmLevels - 1 && u[c] > kUcmLevelEdges[b + 1]) ++b;
        level = static_cast<int8_t>(b);
      }
      edges_.Add(r, c, EdgePixel{u[c], level});
    }
  }
  edges_.Finish();
}

void BoxFeatureExtractor::HistogramOf(const cv::Rect& r, double* out) const {
  if (r.area() <= 0) return;
  constexpr int B = kColourHistogramBins;
  const FeatureScratch& s = *buffers_->lease;
  const int max_rows = std::max(1, 65535 / r.width);  // strips of < 2^16 pixels
  for (int y0 = r.y; y0 < r.y + r.height; y0 += max_rows) {
    const int y1 = std::min(r.y + r.height, y0 + max_rows);
    for (int ch = 0; ch < 3; ++ch) {
      const uint16_t* base = s.hist[ch].data();
      const uint16_t* a = base + (static_cast<size_t>(y0) * s.stride + r.x) * B;
      const uint16_t* b = base + (static_cast<size_t>(y0) * s.stride + r.x + r.width) * B;
      const uint16_t* c = base + (static_cast<size_t>(y1) * s.stride + r.x) * B;
      const uint16_t* d = base + (static_cast<size_t>(y1) * s.stride + r.x + r.width) * B;
      for (int k = 0; k < B; ++k) out[ch * B + k] += static_cast<uint16_t>(d[k] - b[k] - c[k] + a[k]);
    }
  }
}

double BoxFeatureExtractor::Sum(const cv::Mat& integral, const cv::Rect& r) {
  return integral.at<double>(r.y + r.height, r.x + r.width) - integral.at<double>(r.y, r.x + r.width) -
         integral.at<double>(r.y + r.height, r.x) + integral.at<double>(r.y, r.x);
}

BoxFeatureExtractor::EdgeStats BoxFeatureExtractor::EdgeStatsOf(const cv::Rect& box, const cv::Rect& centre) const {
  EdgeStats e;
  edges_.ForEachIn(box, [&](int col, int row, const EdgePixel& p) {
    e.max = std::max(e.max, p.value);
    e.sum += p.value;
    if (p.level >= 0) ++e.levels[p.level];
    if (col >= centre.x && col < centre.x + centre.width && row >= centre.y && row < centre.y + centre.height) {
      e.centre_sum += p.value;
    }
  });
  return e;
}

BoxFeatureVector BoxFeatureExtractor::Appearance(const cv::Rect& box_in, float objectness) const {
  BoxFeatureVector f{};
  const cv::Rect box = box_in & cv::Rect(0, 0, size_.width, size_.height);
  if (box.area() <= 0) return f;
  const double W = size_.width, H = size_.height, w = box.width, h = box.height;
  const double area = w * h;

  // Edge cue.
  const int cw = std::max(1, box.width / 2), chh = std::max(1, box.height / 2);
  const cv::Rect centre(box.x + (box.width - cw) / 2, box.y + (box.height - chh) / 2, cw, chh);
  const EdgeStats e = EdgeStatsOf(box, centre);
  f[0] = e.max;
  int level_total = 0, level_max = 0;
  for (int c : e.levels) {
    level_total += c;
    level_max = std::max(level_max, c);
  }
  f[1] = level_total > 0 ? static_cast<float>(static_cast<double>(level_max) / level_total) : 0.f;
  f[2] = static_cast<float>(e.centre_sum / centre.area());
  f[3] = static_cast<float>(e.sum / area);

  // Pseudo-distance.
  f[4] = static_cast<float>(area / (W * H));
  f[5] = static_cast<float>(w / h);
  f[6] = static_cast<float>((box.x + w / 2) / W);
  f[7] = static_cast<float>((box.y + h / 2) / H);
  f[8] = static_cast<float>(w / W);
  f[9] = static_cast<float>(h / H);
  f[10] = objectness;

  // Colour: deviations and box-vs-ring histogram contrast.
  const int gx0 = std::max(0, box.x - box.width / 2), gy0 = std::max(0, box.y - box.height / 2);
  const int gx1 = std::min(size_.width, box.x + box.width + box.width / 2);
  const int gy1 = std::min(size_.height, box.y + box.height + box.height / 2);
  const cv::Rect grown(gx0, gy0, gx1 - gx0, gy1 - gy0);
  double in_box[3 * kColourHistogramBins] = {}, in_grown[3 * kColourHistogramBins] = {};
  HistogramOf(box, in_box);
  HistogramOf(grown, in_grown);
  const FeatureScratch& s = *buffers_->lease;
  for (int ch = 0; ch < 3; ++ch) {
    const double mean = Sum(s.sum[ch], box) / area;
    const double var = Sum(s.sqsum[ch], box) / area - mean * mean;
    f[11 + ch] = static_cast<float>(std::sqrt(std::max(0.0, var)));
    double dot = 0, nb = 0, nr = 0;
    for (int k = ch * kColourHistogramBins; k < (ch + 1) * kColourHistogramBins; ++k) {
      const double ring = in_grown[k] - in_box[k];
      dot += in_box[k] * ring;
      nb += in_box[k] * in_box[k];
      nr += ring * ring;
    }
    // An empty ring (the box covers the image) gives no contrast evidence:
    // 0, as the authors' code (0/0 = NaN, NaN features set to 0).
    f[14 + ch] = (nb > 0 && nr > 0) ? static_cast<float>(1.0 - dot / std::sqrt(nb * nr)) : 0.f;
  }
  return f;
}

}  // namespace org::detect
