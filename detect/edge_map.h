#pragma once

// Stage 1 of the detector: the occlusion-edge map of the current frame.
//
// The paper uses structured-forest edges turned into closed boundaries with
// strengths in [0, 1] (a "ucm"). Their model is not available here, so the
// stage is pluggable: a model-free default (see the implementation's header
// for the method chosen by measurement) and, when the user has one, an
// OpenCV-format structured-edge model (cv::ximgproc::StructuredEdgeDetection).

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::detect {

// Edge strength and orientation on the image grid (same size as the input
// to Detect()). strength: CV_32F in [0, 1], 0 off the edges, thin (one pixel
// wide after non-maximum suppression). orientation: CV_32F in [0, pi),
// the edge's normal direction, as EdgeBoxes needs it.
struct EdgeMap {
  cv::Mat strength;
  cv::Mat orientation;
  // The strength before thinning (CV_32F, [0, 1]): the structured forest's
  // probabilities, the gradient detector's dense strength (empty where a
  // detector has none). The far-floor stage's guided edges read it.
  cv::Mat soft;
};

enum class EdgeMethod {
  kGradient,         // model-free default (see edge_map.cc)
  kStructuredForest  // cv::ximgproc structured edges from a user's model file
};

// Variants of the model-free detector (compared in the report of
// bench/edge_quality_bench.cc; the defaults are the winner).
enum class EdgeAggregation {
  kNone,       // thin multi-scale gradient edges as they are
  kFragments,  // each fragment between junctions takes its blended mean strength
};

// The model-free detector (gradient_edges.h): colour gradients at several
// Gaussian scales, max over channels, scale-normalised and averaged over the
// scales (fine texture fades at the coarse scales, object outlines do not),
// mapped to [0, 1] by 1 - exp(-m / saturation), thinned by non-maximum
// suppression along the normal.
struct GradientEdgeOptions {
  // Gaussian scales in pixels of the working image.
  std::vector<double> sigmas = {1.0, 2.0, 4.0};
  // Colour space of the gradients: CIE Lab (true) or RGB (false). On
  // rendered frames (bench/edge_quality_bench.cc) both reach boundary F 0.22;
  // RGB, max over three noisy channels, gives about twice the noise
  // fragments on grainy input (slower proposals), so Lab is the default.
  bool lab = true;
  // Scale-normalised gradient (about the step contrast, channels in [0, 1])
  // at which the strength reaches 1 - 1/e.
  double saturation = 0.12;
  // Non-maximum suppression: a pixel survives when it is at least as strong
  // as its neighbours at +-nms_radius along the normal, times nms_margin.
  int nms_radius = 1;
  double nms_margin = 1.0;
  // NMS along the image gradient's normal (true) or along the output
  // orientation from the smoothed strength (false, as Dollar's toolbox).
  bool nms_along_gradient = true;
  // Edges weaker than this are set to 0.
  double min_strength = 0.02;
  EdgeAggregation aggregation = EdgeAggregation::kNone;
  // kFragments: weight of the fragment mean against the pixel's own value.
  double fragment_weight = 0.5;
  bool Check(std::string* why) const;
};

struct EdgeOptions {
  EdgeMethod method = EdgeMethod::kGradient;
  GradientEdgeOptions gradient;  // for kGradient
  // Path of an OpenCV-format structured edge model (model.yml.gz); required
  // for kStructuredForest.
  std::string model_path;
  // kStructuredForest: the dense probabilities times this before thinning
  // (StructuredEdgeDetector). A forest of few trees votes weakly (outlines
  // at 0.2-0.5); at 2 the proposals' absolute thresholds see the range they
  // were set for: on a validation render (issue 14 note) 2 raised the
  // obstacles with a proposal of box IoU >= 0.7 in the top 1000 from 64.7%
  // to 69.3%; 3 gave 68.6%.
  float forest_gain = 2.f;
  // kStructuredForest: the pixels at the bottom and side borders get all
  // the forest's votes (ForestBorders, structured_edges.h), so an obstacle
  // cut by the image keeps its outline to the border; false gives OpenCV's
  // fading borders (the behaviour before; the shipped model was trained on
  // them). On the four validation renders (issue 14 note, session 17) the
  // obstacles cut by a border with a box of IoU >= 0.7 among the first 1000
  // proposals went from 17 of 41 to 26, all obstacles from 78.2% to 79.0%
  // (the mean of the four); ITPR with the shipped model moved by -0.8 to 0.
  bool full_border_votes = true;
  bool Check(std::string* why) const;
};

class EdgeDetector {
 public:
  virtual ~EdgeDetector() = default;
  // `bgr`: 8-bit 3-channel image at the working resolution.
  virtual EdgeMap Detect(const cv::Mat& bgr) const = 0;
  virtual std::string Name() const = 0;
};

// Throws org::Error naming the model file when it cannot be loaded.
std::unique_ptr<EdgeDetector> CreateEdgeDetector(const EdgeOptions& options);

// Edge orientation (normal direction, [0, pi)) of an edge-strength image, as
// Dollar's toolbox computes it: E smoothed by a triangle filter of radius 4,
// first and second derivatives, O = mod(atan(Oyy * sign(-Oxy) / (Oxx + 1e-5)), pi)
// (sign(0) taken as +1 so that exactly horizontal edges get pi/2).
// `where` (optional, CV_32F of the same size): the orientation is computed
// only at its pixels > 0 and is 0 elsewhere (the detectors pass their thin
// edges: the later stages read the orientation nowhere else).
cv::Mat ComputeEdgeOrientation(const cv::Mat& strength, const cv::Mat& where = cv::Mat());

// Non-maximum suppression of `strength` along the normal `orientation`
// (both CV_32F): a pixel is kept when strength * margin >= the bilinear
// samples at +-1..radius pixels along the normal (strictly greater than
// those on the - side, so a two-pixel plateau keeps one); others become 0.
// Pixels with 0 < strength <= min_strength become 0 untested (what a later
// threshold at min_strength does; the orientation there is not read).
cv::Mat SuppressNonMaxima(const cv::Mat& strength, const cv::Mat& orientation, int radius = 1,
                          float margin = 1.01f, float min_strength = 0.f);

std::string EdgeMethodName(EdgeMethod method);

}  // namespace org::detect
