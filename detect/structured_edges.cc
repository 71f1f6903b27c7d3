#include "detect/structured_edges.h"

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::detect {
namespace {

// OpenCV's loader trusts the file (a missing option divides by zero), so the
// keys it reads are checked here first.
void ValidateModelFile(const std::string& path) {
  cv::FileStorage file;
  try {
    file.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw Error("structured edge model '" + path + "': not an OpenCV FileStorage file (" + e.err + ")");
  }
  if (!file.isOpened()) throw Error("structured edge model '" + path + "': cannot be opened as an OpenCV FileStorage file");
  const cv::FileNode options = file["options"];
  if (!options.isMap()) throw Error("structured edge model '" + path + "': key 'options': expected a map of forest options");
  for (const char* key : {"stride", "shrinkNumber", "patchSize", "patchInnerSize", "numberOfGradientOrientations",
                          "gradientSmoothingRadius", "regFeatureSmoothingRadius", "ssFeatureSmoothingRadius",
                          "gradientNormalizationRadius", "selfsimilarityGridSize", "numberOfTrees",
                          "numberOfTreesToEvaluate"}) {
    const cv::FileNode node = options[key];
    if (!node.isInt() || static_cast<int>(node) < (std::string(key).find("Radius") != std::string::npos ? 0 : 1)) {
      throw Error("structured edge model '" + path + "': key 'options." + key + "': expected a positive integer");
    }
  }
  for (const char* key : {"childs", "featureIds", "thresholds", "edgeBoundaries", "edgeBins"}) {
    const cv::FileNode node = file[key];
    if (!node.isSeq() || node.size() == 0) {
      throw Error("structured edge model '" + path + "': key '" + key + "': expected a non-empty sequence");
    }
  }
}

}  // namespace

StructuredEdgeDetector::StructuredEdgeDetector(const std::string& model_path) : model_path_(model_path) {
  if (!std::filesystem::is_regular_file(model_path)) {
    throw Error("structured edge model '" + model_path +
                "': no such file (expected an OpenCV-format model such as model.yml.gz)");
  }
  ValidateModelFile(model_path);
  try {
    forest_ = cv::ximgproc::createStructuredEdgeDetection(model_path);
  } catch (const cv::Exception& e) {
    throw Error("structured edge model '" + model_path +
                "': could not be loaded as an OpenCV structured edge forest (" + e.err + ")");
  }
  if (forest_.empty()) {
    throw Error("structured edge model '" + model_path + "': could not be loaded");
  }
}

EdgeMap StructuredEdgeDetector::Detect(const cv::Mat& bgr) const {
  ORG_CHECK(bgr.type() == CV_8UC3) << "edge detection needs an 8-bit BGR image";
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32F, 1.0 / 255.0);
  cv::Mat dense;
  forest_->detectEdges(rgb, dense);
  EdgeMap edges;
  edges.orientation = ComputeEdgeOrientation(dense);
  edges.strength = SuppressNonMaxima(dense, edges.orientation, 2, 1.f);
  cv::min(cv::max(edges.strength, 0.0), 1.0, edges.strength);
  return edges;
}

}  // namespace org::detect
