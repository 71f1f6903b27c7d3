#include "detect/box_features.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::detect {
namespace {

// Upper edges of the ucm level bins (reference_notes item 6); pixels <= 0.01 ignored.
constexpr std::array<float, 11> kUcmLevelEdges = {0.01f, 0.0114f, 0.0155f, 0.024f, 0.043f, 0.08f,
                                                  0.154f, 0.27f, 0.38f, 0.55f, 1.0f};
constexpr int kUcmLevels = 10;

}  // namespace

const std::array<std::string, kNumBoxFeatures>& BoxFeatureNames() {
  static const std::array<std::string, kNumBoxFeatures> names = {
      "max_edge",       "edge_level_share", "centre_edge_mean", "box_edge_mean", "area",
      "aspect_ratio",   "centre_x",         "centre_y",         "width",         "height",
      "objectness",     "hue_std",          "saturation_std",   "value_std",     "hue_contrast",
      "saturation_contrast", "value_contrast", "homography_error", "deviation_angle"};
  return names;
}

cv::Rect ToPixelRect(const cv::Rect2f& box, cv::Size size) {
  const int x0 = std::clamp(static_cast<int>(std::lround(box.x)), 0, size.width);
  const int y0 = std::clamp(static_cast<int>(std::lround(box.y)), 0, size.height);
  const int x1 = std::clamp(static_cast<int>(std::lround(box.x + box.width)), 0, size.width);
  const int y1 = std::clamp(static_cast<int>(std::lround(box.y + box.height)), 0, size.height);
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
}

BoxFeatureExtractor::BoxFeatureExtractor(const cv::Mat& bgr, const cv::Mat& ucm) : size_(bgr.size()) {
  ORG_CHECK(bgr.type() == CV_8UC3) << "box features need an 8-bit BGR image";
  ORG_CHECK(ucm.type() == CV_32F && ucm.size() == bgr.size()) << "ucm must be CV_32F of the image size";
  cv::integral(ucm, ucm_sum_, CV_64F);

  // ucm level bins (255 = not counted).
  cv::Mat level(ucm.size(), CV_8UC1, cv::Scalar(255));
  for (int r = 0; r < ucm.rows; ++r) {
    const float* u = ucm.ptr<float>(r);
    uint8_t* l = level.ptr<uint8_t>(r);
    for (int c = 0; c < ucm.cols; ++c) {
      if (u[c] <= kUcmLevelEdges[0]) continue;
      int b = 0;
      while (b < kUcmLevels - 1 && u[c] > kUcmLevelEdges[b + 1]) ++b;
      l[c] = static_cast<uint8_t>(b);
    }
  }
  levels_.Build(level, kUcmLevels, 1);

  // Column sparse tables for the box maximum.
  ucm_column_max_.push_back(ucm.clone());
  for (int k = 1; (1 << k) <= ucm.rows; ++k) {
    const cv::Mat& prev = ucm_column_max_.back();
    const int half = 1 << (k - 1);
    cv::Mat next(ucm.rows - (1 << k) + 1, ucm.cols, CV_32F);
    for (int r = 0; r < next.rows; ++r) {
      const float* a = prev.ptr<float>(r);
      const float* b = prev.ptr<float>(r + half);
      float* o = next.ptr<float>(r);
      for (int c = 0; c < next.cols; ++c) o[c] = std::max(a[c], b[c]);
    }
    ucm_column_max_.push_back(next);
  }

  // HSV in [0, 1] and the bins of the three channels (one 3-channel index image).
  cv::Mat bgr_f, hsv;
  bgr.convertTo(bgr_f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(bgr_f, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> channels;
  cv::split(hsv, channels);
  channels[0] *= 1.0 / 360.0;
  cv::Mat bins(bgr.size(), CV_8UC3);
  for (int ch = 0; ch < 3; ++ch) {
    cv::integral(channels[ch], hsv_sum_[ch], hsv_sqsum_[ch], CV_64F, CV_64F);
    for (int r = 0; r < bins.rows; ++r) {
      const float* v = channels[ch].ptr<float>(r);
      uint8_t* b = bins.ptr<uint8_t>(r);
      for (int c = 0; c < bins.cols; ++c) {
        b[3 * c + ch] = static_cast<uint8_t>(
            std::clamp(static_cast<int>(v[c] * kColourHistogramBins), 0, kColourHistogramBins - 1));
      }
    }
  }
  hist_.Build(bins, kColourHistogramBins, 3);
}

// bin_index: CV_8UC(channels_total); channel j's value b counts in bin
// j * num_bins + b (values >= num_bins are skipped).
void BoxFeatureExtractor::BinIntegral::Build(const cv::Mat& bin_index, int num_bins, int channels_total) {
  bins = num_bins * channels_total;
  stride = bin_index.cols + 1;
  data.assign(static_cast<size_t>(bin_index.rows + 1) * stride * bins, 0);
  std::vector<int32_t> row_acc(bins);
  for (int r = 0; r < bin_index.rows; ++r) {
    std::fill(row_acc.begin(), row_acc.end(), 0);
    const uint8_t* in = bin_index.ptr<uint8_t>(r);
    const int32_t* above = data.data() + (static_cast<size_t>(r) * stride + 1) * bins;
    int32_t* out = data.data() + (static_cast<size_t>(r + 1) * stride + 1) * bins;
    for (int c = 0; c < bin_index.cols; ++c) {
      for (int j = 0; j < channels_total; ++j) {
        const int b = in[c * channels_total + j];
        if (b < num_bins) ++row_acc[j * num_bins + b];
      }
      for (int k = 0; k < bins; ++k) out[k] = above[k] + row_acc[k];
      above += bins;
      out += bins;
    }
  }
}

void BoxFeatureExtractor::BinIntegral::Sum(const cv::Rect& r, double* out) const {
  const int32_t* a = At(r.y, r.x);
  const int32_t* b = At(r.y, r.x + r.width);
  const int32_t* c = At(r.y + r.height, r.x);
  const int32_t* d = At(r.y + r.height, r.x + r.width);
  for (int k = 0; k < bins; ++k) out[k] += static_cast<double>(d[k] - b[k] - c[k] + a[k]);
}

double BoxFeatureExtractor::Sum(const cv::Mat& integral, const cv::Rect& r) const {
  if (integral.depth() == CV_64F) {
    return integral.at<double>(r.y + r.height, r.x + r.width) - integral.at<double>(r.y, r.x + r.width) -
           integral.at<double>(r.y + r.height, r.x) + integral.at<double>(r.y, r.x);
  }
  return static_cast<double>(integral.at<int>(r.y + r.height, r.x + r.width) -
                             integral.at<int>(r.y, r.x + r.width) - integral.at<int>(r.y + r.height, r.x) +
                             integral.at<int>(r.y, r.x));
}

float BoxFeatureExtractor::MaxUcm(const cv::Rect& r) const {
  if (r.area() <= 0) return 0.f;
  int k = 0;
  while ((2 << k) <= r.height) ++k;
  const cv::Mat& table = ucm_column_max_[k];
  const float* top = table.ptr<float>(r.y);
  const float* bottom = table.ptr<float>(r.y + r.height - (1 << k));
  float m = 0.f;
  for (int c = r.x; c < r.x + r.width; ++c) m = std::max({m, top[c], bottom[c]});
  return m;
}

BoxFeatureVector BoxFeatureExtractor::Appearance(const cv::Rect& box_in, float objectness) const {
  BoxFeatureVector f{};
  const cv::Rect box = box_in & cv::Rect(0, 0, size_.width, size_.height);
  if (box.area() <= 0) return f;
  const double W = size_.width, H = size_.height, w = box.width, h = box.height;
  const double area = w * h;

  // Edge cue.
  f[0] = MaxUcm(box);
  double levels[kUcmLevels] = {};
  levels_.Sum(box, levels);
  double level_total = 0, level_max = 0;
  for (double c : levels) {
    level_total += c;
    level_max = std::max(level_max, c);
  }
  f[1] = level_total > 0 ? static_cast<float>(level_max / level_total) : 0.f;
  const int cw = std::max(1, box.width / 2), chh = std::max(1, box.height / 2);
  const cv::Rect centre(box.x + (box.width - cw) / 2, box.y + (box.height - chh) / 2, cw, chh);
  f[2] = static_cast<float>(Sum(ucm_sum_, centre) / centre.area());
  f[3] = static_cast<float>(Sum(ucm_sum_, box) / area);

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
  hist_.Sum(box, in_box);
  hist_.Sum(grown, in_grown);
  for (int ch = 0; ch < 3; ++ch) {
    const double mean = Sum(hsv_sum_[ch], box) / area;
    const double var = Sum(hsv_sqsum_[ch], box) / area - mean * mean;
    f[11 + ch] = static_cast<float>(std::sqrt(std::max(0.0, var)));
    double dot = 0, nb = 0, nr = 0;
    for (int k = ch * kColourHistogramBins; k < (ch + 1) * kColourHistogramBins; ++k) {
      const double ring = in_grown[k] - in_box[k];
      dot += in_box[k] * ring;
      nb += in_box[k] * in_box[k];
      nr += ring * ring;
    }
    f[14 + ch] = (nb > 0 && nr > 0) ? static_cast<float>(1.0 - dot / std::sqrt(nb * nr)) : 1.f;
  }
  return f;
}

}  // namespace org::detect
