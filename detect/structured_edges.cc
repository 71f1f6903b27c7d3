#include "detect/structured_edges.h"

#include <opencv2/core.hpp>

#include "core/error.h"
#include "detect/edge_fragments.h"

namespace org::detect {

int BorderVoteMargin(const StructuredEdgeOptions& options) {
  const int cycle = options.stride * 2 * options.trees_to_evaluate;
  return (options.inner_size + cycle - 1) / cycle * cycle;
}

StructuredEdgeDetector::StructuredEdgeDetector(const std::string& model_path, StructuredEdgeDetectorOptions options)
    : model_path_(model_path), options_(options), forest_(StructuredEdgeForest::Load(model_path)) {
  if (!options.use_opencv) return;
  try {
    opencv_ = cv::ximgproc::createStructuredEdgeDetection(model_path);
  } catch (const cv::Exception& e) {
    throw Error("structured edge model '" + model_path +
                "': could not be loaded as an OpenCV structured edge forest (" + e.err + ")");
  }
  if (opencv_.empty()) throw Error("structured edge model '" + model_path + "': could not be loaded by OpenCV");
}

EdgeMap StructuredEdgeDetector::Detect(const cv::Mat& bgr) const {
  const cv::Mat rgb = ToForestInput(bgr);
  const ForestBorders& b = options_.borders;
  const int margin = BorderVoteMargin(forest_.options);
  const int top = b.top ? margin : 0, bottom = b.bottom ? margin : 0;
  const int left = b.left ? margin : 0, right = b.right ? margin : 0;
  cv::Mat padded = rgb;
  if (top + bottom + left + right > 0) cv::copyMakeBorder(rgb, padded, top, bottom, left, right, cv::BORDER_REFLECT);
  cv::Mat dense;
  if (opencv_) {
    opencv_->detectEdges(padded, dense);
  } else {
    dense = forest_.PredictDense(padded);
  }
  if (padded.data != rgb.data) dense = dense(cv::Rect(left, top, rgb.cols, rgb.rows)).clone();
  if (options_.gain != 1.f) dense *= options_.gain;
  EdgeMap edges;
  edges.orientation = ComputeEdgeOrientation(dense);
  edges.strength = SuppressNonMaxima(dense, edges.orientation, 2, 1.f);
  cv::min(cv::max(edges.strength, 0.0), 1.0, edges.strength);
  BlendWithFragmentMeans(&edges.strength, 0.02f, options_.fragment_weight);
  cv::min(cv::max(dense, 0.0), 1.0, edges.soft);
  return edges;
}

}  // namespace org::detect
