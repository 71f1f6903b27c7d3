#include "detect/edge_fragments.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::detect {
namespace {

// 8-neighbour offsets in circular order (N, NE, E, SE, S, SW, W, NW).
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

int CrossingNumber(const cv::Mat& mask, int x, int y) {
  bool on[8];
  for (int k = 0; k < 8; ++k) {
    const int xx = x + kDx[k], yy = y + kDy[k];
    on[k] = xx >= 0 && yy >= 0 && xx < mask.cols && yy < mask.rows && mask.at<uchar>(yy, xx);
  }
  int crossings = 0;
  for (int k = 0; k < 8; ++k) {
    if (!on[k] && on[(k + 1) % 8]) ++crossings;
  }
  return crossings;
}

}  // namespace

EdgeFragments SplitEdgeFragments(const cv::Mat& strength, float min_strength) {
  ORG_CHECK(strength.type() == CV_32FC1) << "edge strength must be CV_32F";
  const cv::Mat mask = strength > min_strength;  // CV_8U 0/255
  cv::Mat junction(strength.size(), CV_8U, cv::Scalar(0));
  cv::Mat plain = mask.clone();
  for (int y = 0; y < mask.rows; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] && CrossingNumber(mask, x, y) >= 3) junction.at<uchar>(y, x) = 255;
    }
  }
  // The junction's edge neighbours go with it: arms that meet there touch
  // each other diagonally and would otherwise stay one fragment.
  cv::dilate(junction, junction, cv::Mat());
  junction &= mask;
  plain.setTo(0, junction);
  EdgeFragments out;
  const int n = cv::connectedComponents(plain, out.labels, 8, CV_32S) - 1;
  std::vector<double> sum(n + 1, 0.0);
  out.pixel_count.assign(n + 1, 0);
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = out.labels.ptr<int>(y);
    const float* s = strength.ptr<float>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (l[x] > 0) {
        sum[l[x]] += s[x];
        ++out.pixel_count[l[x]];
      }
    }
  }
  out.mean_strength.assign(n + 1, 0.f);
  for (int i = 1; i <= n; ++i) out.mean_strength[i] = static_cast<float>(sum[i] / out.pixel_count[i]);

  // Junction pixels join their strongest neighbouring fragment, in passes,
  // so that a junction's centre joins through its already joined neighbours.
  cv::Mat orphans = junction.clone();
  bool changed = true;
  for (int pass = 0; changed; ++pass) {
    changed = false;
    // The first pass looks at plain fragment pixels only, so that a
    // junction's neighbours join the arm they continue.
    const cv::Mat& sources = pass == 0 ? junction : orphans;
    for (int y = 0; y < mask.rows; ++y) {
      for (int x = 0; x < mask.cols; ++x) {
        if (!orphans.at<uchar>(y, x)) continue;
        int best = 0;
        for (int k = 0; k < 8; ++k) {
          const int xx = x + kDx[k], yy = y + kDy[k];
          if (xx < 0 || yy < 0 || xx >= mask.cols || yy >= mask.rows || sources.at<uchar>(yy, xx)) continue;
          const int l = out.labels.at<int>(yy, xx);
          if (l > 0 && (best == 0 || out.mean_strength[l] > out.mean_strength[best])) best = l;
        }
        if (best > 0) {
          out.labels.at<int>(y, x) = best;
          ++out.pixel_count[best];
          orphans.at<uchar>(y, x) = 0;
          changed = true;
        }
      }
    }
  }
  if (cv::countNonZero(orphans) > 0) {
    cv::Mat orphan_labels;
    const int m = cv::connectedComponents(orphans, orphan_labels, 8, CV_32S) - 1;
    std::vector<double> osum(m + 1, 0.0);
    std::vector<int> ocount(m + 1, 0);
    for (int y = 0; y < mask.rows; ++y) {
      for (int x = 0; x < mask.cols; ++x) {
        const int l = orphan_labels.at<int>(y, x);
        if (l <= 0) continue;
        osum[l] += strength.at<float>(y, x);
        ++ocount[l];
        out.labels.at<int>(y, x) = n + l;
      }
    }
    for (int l = 1; l <= m; ++l) {
      out.mean_strength.push_back(static_cast<float>(osum[l] / ocount[l]));
      out.pixel_count.push_back(ocount[l]);
    }
  }
  return out;
}

void BlendWithFragmentMeans(cv::Mat* strength, float min_strength, float weight) {
  if (weight <= 0.f) return;
  const EdgeFragments fragments = SplitEdgeFragments(*strength, min_strength);
  for (int y = 0; y < strength->rows; ++y) {
    float* row = strength->ptr<float>(y);
    const int* l = fragments.labels.ptr<int>(y);
    for (int x = 0; x < strength->cols; ++x) {
      if (l[x] > 0) row[x] = (1.f - weight) * row[x] + weight * fragments.mean_strength[l[x]];
    }
  }
}

}  // namespace org::detect
