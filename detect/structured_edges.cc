#include "detect/structured_edges.h"

#include "core/error.h"
#include "detect/edge_fragments.h"

namespace org::detect {

StructuredEdgeDetector::StructuredEdgeDetector(const std::string& model_path, bool use_opencv, float gain,
                                               float fragment_weight)
    : model_path_(model_path), gain_(gain), fragment_weight_(fragment_weight),
      forest_(StructuredEdgeForest::Load(model_path)) {
  if (!use_opencv) return;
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
  cv::Mat dense;
  if (opencv_) {
    opencv_->detectEdges(rgb, dense);
  } else {
    dense = forest_.PredictDense(rgb);
  }
  if (gain_ != 1.f) dense *= gain_;
  EdgeMap edges;
  edges.orientation = ComputeEdgeOrientation(dense);
  edges.strength = SuppressNonMaxima(dense, edges.orientation, 2, 1.f);
  cv::min(cv::max(edges.strength, 0.0), 1.0, edges.strength);
  BlendWithFragmentMeans(&edges.strength, 0.02f, fragment_weight_);
  return edges;
}

}  // namespace org::detect
