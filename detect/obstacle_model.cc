#include "detect/obstacle_model.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace org::detect {
namespace {

constexpr char kMagic[8] = {'O', 'R', 'G', 'M', 'O', 'D', 'E', 'L'};

template <typename T>
void Put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
void PutString(std::ostream& out, const std::string& s) {
  Put<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}
template <typename T>
T Get(std::istream& in, const std::string& source, const char* what) {
  T v{};
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw FormatError(source, 0, std::string("truncated model file (reading ") + what + ")");
  return v;
}
std::string GetString(std::istream& in, const std::string& source, const char* what, uint32_t max_size) {
  const uint32_t n = Get<uint32_t>(in, source, what);
  if (n > max_size) throw FormatError(source, 0, std::string("implausible length of ") + what);
  std::string s(n, '\0');
  in.read(s.data(), n);
  if (!in) throw FormatError(source, 0, std::string("truncated model file (reading ") + what + ")");
  return s;
}

std::string InfoToYaml(const ObstacleModelInfo& info) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "working_width" << YAML::Value << info.working_width;
  e << YAML::Key << "tracking_width" << YAML::Value << info.tracking_width;
  e << YAML::Key << "min_travel_m" << YAML::Value << info.min_travel_m;
  e << YAML::Key << "seed" << YAML::Value << info.seed;
  e << YAML::Key << "num_frames" << YAML::Value << info.num_frames;
  e << YAML::Key << "num_samples_ar" << YAML::Value << info.num_samples_ar;
  e << YAML::Key << "num_samples_agr" << YAML::Value << info.num_samples_agr;
  e << YAML::Key << "created" << YAML::Value << info.created;
  e << YAML::Key << "roots" << YAML::Value << info.roots;
  e << YAML::Key << "notes" << YAML::Value << info.notes;
  e << YAML::Key << "edge_method" << YAML::Value << info.edge_method;
  e << YAML::Key << "edge_model" << YAML::Value << info.edge_model;
  e << YAML::Key << "proposal_kappa" << YAML::Value << info.proposal_kappa;
  e << YAML::Key << "proposal_refine_at_least_max_boxes" << YAML::Value << info.proposal_refine_at_least_max_boxes;
  e << YAML::Key << "proposal_refine_best_direction" << YAML::Value << info.proposal_refine_best_direction;
  e << YAML::Key << "proposal_mirror_splits" << YAML::Value << info.proposal_mirror_splits;
  e << YAML::Key << "proposal_large_boxes" << YAML::Value << info.proposal_large_boxes;
  e << YAML::Key << "proposal_large_min_side" << YAML::Value << info.proposal_large_min_side;
  e << YAML::Key << "tracker_starts_at_floor_prediction" << YAML::Value << info.tracker_starts_at_floor_prediction;
  e << YAML::Key << "tracker_retry_from_x_fb_px" << YAML::Value << info.tracker_retry_from_x_fb_px;
  e << YAML::Key << "tracker_max_points" << YAML::Value << info.tracker_max_points;
  e << YAML::Key << "confidence_threshold" << YAML::Value << info.confidence_threshold;
  e << YAML::Key << "agr_min_confidence" << YAML::Value << info.agr_min_confidence;
  e << YAML::Key << "max_epipolar_residual" << YAML::Value << info.max_epipolar_residual;
  e << YAML::Key << "yaw_refinement" << YAML::Value << info.yaw_refinement;
  e << YAML::Key << "geometry_proposals" << YAML::Value << info.geometry_proposals;
  e << YAML::EndMap;
  return e.c_str();
}

ObstacleModelInfo InfoFromYaml(const std::string& text, const std::string& source) {
  ObstacleModelInfo info;
  try {
    const YAML::Node n = YAML::Load(text);
    info.working_width = n["working_width"].as<int>();
    info.tracking_width = n["tracking_width"].as<int>(0);  // absent in older files: the working width
    info.min_travel_m = n["min_travel_m"].as<double>();
    info.seed = n["seed"].as<uint64_t>();
    info.num_frames = n["num_frames"].as<size_t>();
    info.num_samples_ar = n["num_samples_ar"].as<size_t>();
    info.num_samples_agr = n["num_samples_agr"].as<size_t>();
    info.created = n["created"].as<std::string>("");
    info.roots = n["roots"].as<std::string>("");
    info.notes = n["notes"].as<std::string>("");
    info.edge_method = n["edge_method"].as<std::string>("gradient");
    info.edge_model = n["edge_model"].as<std::string>("");
    info.proposal_kappa = n["proposal_kappa"].as<float>(1.7f);
    info.proposal_refine_at_least_max_boxes = n["proposal_refine_at_least_max_boxes"].as<bool>(false);
    info.proposal_refine_best_direction = n["proposal_refine_best_direction"].as<bool>(false);
    info.proposal_mirror_splits = n["proposal_mirror_splits"].as<int>(0);
    info.proposal_large_boxes = n["proposal_large_boxes"].as<int>(0);
    info.proposal_large_min_side = n["proposal_large_min_side"].as<float>(0.15f);
    info.tracker_starts_at_floor_prediction = n["tracker_starts_at_floor_prediction"].as<bool>(false);
    info.tracker_retry_from_x_fb_px = n["tracker_retry_from_x_fb_px"].as<float>(0.f);
    info.tracker_max_points = n["tracker_max_points"].as<int>(3000);
    info.yaw_refinement = n["yaw_refinement"].as<bool>(false);
    info.geometry_proposals = n["geometry_proposals"].as<bool>(false);
    info.confidence_threshold = n["confidence_threshold"].as<double>(0.1);
    info.agr_min_confidence = n["agr_min_confidence"].as<double>(0.1);
    info.max_epipolar_residual = n["max_epipolar_residual"].as<float>(0.f);
  } catch (const YAML::Exception& e) {
    throw FormatError(source, "info", std::string("bad training info: ") + e.what());
  }
  if (info.working_width < 0) throw FormatError(source, "info.working_width", "expected >= 0");
  if (!(info.proposal_kappa > 0 && info.proposal_kappa < 10)) {
    throw FormatError(source, "info.proposal_kappa", "expected a value in (0, 10)");
  }
  if (!(info.tracker_retry_from_x_fb_px >= 0.f)) {
    throw FormatError(source, "info.tracker_retry_from_x_fb_px", "expected >= 0 (0 = off)");
  }
  if (!(info.confidence_threshold >= 0)) {
    throw FormatError(source, "info.confidence_threshold", "expected >= 0 (tau_gc; 0 = no box is routed for its confidence)");
  }
  if (!(info.agr_min_confidence >= 0)) throw FormatError(source, "info.agr_min_confidence", "expected >= 0");
  if (!(info.max_epipolar_residual >= 0)) {
    throw FormatError(source, "info.max_epipolar_residual", "expected >= 0 (px; 0 = off)");
  }
  if (info.tracker_max_points < 0) {
    throw FormatError(source, "info.tracker_max_points", "expected >= 0 (0 = every edge point)");
  }
  if (info.proposal_mirror_splits < 0) {
    throw FormatError(source, "info.proposal_mirror_splits", "expected >= 0 (0 = none)");
  }
  if (info.proposal_large_boxes < 0) {
    throw FormatError(source, "info.proposal_large_boxes", "expected >= 0 (0 = none)");
  }
  if (!(info.proposal_large_min_side > 0 && info.proposal_large_min_side <= 1)) {
    throw FormatError(source, "info.proposal_large_min_side", "expected a share of the image's shorter side in (0, 1]");
  }
  if (info.tracking_width < 0) throw FormatError(source, "info.tracking_width", "expected >= 0 (0 = the working width)");
  if (info.edge_method != "gradient" && info.edge_method != "structured-forest") {
    throw FormatError(source, "info.edge_method", "expected 'gradient' or 'structured-forest', got '" + info.edge_method + "'");
  }
  if (info.edge_method == "structured-forest" && info.edge_model.empty()) {
    throw FormatError(source, "info.edge_model", "a model trained on structured-forest edges must name its edge model");
  }
  return info;
}

}  // namespace

std::vector<int> FeatureIndicesOf(const std::string& name) {
  std::vector<int> all(kNumBoxFeatures);
  for (int i = 0; i < kNumBoxFeatures; ++i) all[i] = i;
  if (name == kForestAGR) return all;
  auto drop = [&all](std::initializer_list<int> features) {
    std::erase_if(all, [&](int i) { return std::find(features.begin(), features.end(), i) != features.end(); });
    return all;
  };
  if (name == kForestAR) return drop({kFeatureHomographyError, kFeatureDeviationAngle, kFeatureParallaxHeight});
  // Without the parallax's size: the pixel error and the height it gives.
  if (name == kForestAGRNoHomographyError) return drop({kFeatureHomographyError, kFeatureParallaxHeight});
  if (name == kForestAGRNoDeviationAngle) return drop({kFeatureDeviationAngle});
  throw Error("unknown forest '" + name + "' (known: AGR, AR, AGR-no-homography-error, AGR-no-deviation-angle)");
}

void ObstacleModel::SetForest(const std::string& name, NamedForest forest) {
  ORG_CHECK(!forest.forest.empty()) << "forest " << name << " is empty";
  ORG_CHECK_EQ(static_cast<int>(forest.feature_indices.size()), forest.forest.num_features());
  forests_[name] = std::move(forest);
}

const NamedForest& ObstacleModel::Forest(const std::string& name) const {
  auto it = forests_.find(name);
  if (it == forests_.end()) {
    std::string have;
    for (const auto& [n, f] : forests_) have += (have.empty() ? "" : ", ") + n;
    throw Error("the model has no forest '" + name + "' (it has: " + (have.empty() ? "none" : have) +
                "); train it with `org train --variants`");
  }
  return it->second;
}

bool ObstacleModel::ReadsFeatures(int first, int last) const {
  for (const auto& [name, f] : forests_) {
    for (int i : f.feature_indices) {
      if (i >= first && i <= last) return true;
    }
  }
  return false;
}

std::vector<std::string> ObstacleModel::ForestNames() const {
  std::vector<std::string> names;
  for (const auto& [n, f] : forests_) names.push_back(n);
  return names;
}

float ObstacleModel::Predict(const std::string& name, const BoxFeatureVector& features) const {
  const NamedForest& f = Forest(name);
  float x[kNumBoxFeatures];
  for (size_t i = 0; i < f.feature_indices.size(); ++i) x[i] = features[f.feature_indices[i]];
  return f.forest.Predict(x);
}

std::string ObstacleModel::Serialize() const {
  std::ostringstream out(std::ios::binary);
  out.write(kMagic, sizeof(kMagic));
  Put<uint32_t>(out, kObstacleModelVersion);
  PutString(out, InfoToYaml(info));
  Put<uint32_t>(out, static_cast<uint32_t>(forests_.size()));
  for (const auto& [name, f] : forests_) {
    PutString(out, name);
    Put<uint32_t>(out, static_cast<uint32_t>(f.feature_indices.size()));
    for (int i : f.feature_indices) Put<uint8_t>(out, static_cast<uint8_t>(i));
    Put<double>(out, f.summary.oob_mse);
    f.forest.Write(out);
  }
  return out.str();
}

ObstacleModel ObstacleModel::Deserialize(const std::string& bytes, const std::string& source) {
  std::istringstream in(bytes, std::ios::binary);
  char magic[sizeof(kMagic)];
  in.read(magic, sizeof(magic));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    throw FormatError(source, 0, "not an org obstacle model (expected the magic 'ORGMODEL')");
  }
  const uint32_t version = Get<uint32_t>(in, source, "the version");
  if (version != kObstacleModelVersion) {
    throw FormatError(source, 0, "model format version " + std::to_string(version) + ", this build reads " +
                                     std::to_string(kObstacleModelVersion));
  }
  ObstacleModel model;
  model.info = InfoFromYaml(GetString(in, source, "the training info", 1 << 20), source);
  const uint32_t count = Get<uint32_t>(in, source, "the forest count");
  if (count == 0 || count > 64) throw FormatError(source, 0, "forest count " + std::to_string(count) + " not in 1..64");
  for (uint32_t k = 0; k < count; ++k) {
    const std::string name = GetString(in, source, "a forest name", 256);
    NamedForest f;
    const uint32_t nf = Get<uint32_t>(in, source, "a feature count");
    if (nf == 0 || nf > kNumBoxFeatures) throw FormatError(source, 0, "forest '" + name + "': bad feature count");
    for (uint32_t i = 0; i < nf; ++i) {
      const int idx = Get<uint8_t>(in, source, "a feature index");
      if (idx >= kNumBoxFeatures) throw FormatError(source, 0, "forest '" + name + "': feature index out of range");
      f.feature_indices.push_back(idx);
    }
    f.summary.oob_mse = Get<double>(in, source, "the OOB error");
    f.forest = RegressionForest::Read(in, source);
    if (f.forest.num_features() != static_cast<int>(nf)) {
      throw FormatError(source, 0, "forest '" + name + "': feature count disagrees with its trees");
    }
    model.forests_[name] = std::move(f);
  }
  if (in.peek() != std::char_traits<char>::eof()) throw FormatError(source, 0, "trailing bytes after the last forest");
  return model;
}

void ObstacleModel::Save(const std::filesystem::path& path) const { WriteFileAtomic(path, Serialize()); }

ObstacleModel ObstacleModel::Load(const std::filesystem::path& path) {
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open model file " + path.string());
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ObstacleModel model = Deserialize(bytes, path.string());
  std::filesystem::path edges = model.info.edge_model;
  if (!edges.empty() && edges.is_relative()) model.info.edge_model = (path.parent_path() / edges).lexically_normal().string();
  return model;
}

}  // namespace org::detect
