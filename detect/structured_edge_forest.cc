#include "detect/structured_edge_forest.h"

#include <zlib.h>

#include <algorithm>

#include <opencv2/core/utility.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace org::detect {
namespace {

// gzip (RFC 1952) of `text`, what cv::FileStorage reads from a `.gz` file.
std::string Gzip(const std::string& text, const std::filesystem::path& path) {
  z_stream stream{};
  if (deflateInit2(&stream, Z_BEST_COMPRESSION, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw Error("structured edge model '" + path.string() + "': zlib initialisation failed");
  }
  std::string out(deflateBound(&stream, text.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  stream.avail_in = static_cast<uInt>(text.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  if (status != Z_STREAM_END) throw Error("structured edge model '" + path.string() + "': compression failed");
  return out;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct OptionKey {
  const char* name;
  int StructuredEdgeOptions::*field;
};

const std::vector<OptionKey>& OptionKeys() {
  static const std::vector<OptionKey> keys = {
      {"stride", &StructuredEdgeOptions::stride},
      {"shrinkNumber", &StructuredEdgeOptions::shrink},
      {"patchSize", &StructuredEdgeOptions::patch_size},
      {"patchInnerSize", &StructuredEdgeOptions::inner_size},
      {"numberOfGradientOrientations", &StructuredEdgeOptions::orientations},
      {"gradientSmoothingRadius", &StructuredEdgeOptions::gradient_smoothing_radius},
      {"regFeatureSmoothingRadius", &StructuredEdgeOptions::regular_smoothing_radius},
      {"ssFeatureSmoothingRadius", &StructuredEdgeOptions::self_similarity_smoothing_radius},
      {"gradientNormalizationRadius", &StructuredEdgeOptions::gradient_normalization_radius},
      {"selfsimilarityGridSize", &StructuredEdgeOptions::grid_size},
      {"numberOfTrees", &StructuredEdgeOptions::trees},
      {"numberOfTreesToEvaluate", &StructuredEdgeOptions::trees_to_evaluate},
  };
  return keys;
}

// Reads a sequence of int (or float) lists and concatenates them.
template <typename T>
std::vector<T> ReadConcatenated(const cv::FileStorage& file, const char* key, const std::string& path) {
  const cv::FileNode node = file[key];
  if (!node.isSeq() || node.size() == 0) throw FormatError(path, key, "expected a non-empty sequence of lists");
  std::vector<T> all, part;
  for (cv::FileNodeIterator it = node.begin(); it != node.end(); ++it) {
    if (!(*it).isSeq()) throw FormatError(path, key, "expected a sequence of lists");
    part.clear();
    (*it) >> part;
    all.insert(all.end(), part.begin(), part.end());
  }
  return all;
}

}  // namespace

void StructuredEdgeForest::Validate(const std::string& context) const {
  std::string why;
  if (!options.Check(&why)) throw Error(context + ": options: " + why);
  if (static_cast<int>(trees.size()) != options.trees) {
    throw Error(context + ": " + std::to_string(trees.size()) + " trees, options say " + std::to_string(options.trees));
  }
  const int features = options.NumFeatures();
  const int bins = options.inner_size * options.inner_size;
  for (size_t t = 0; t < trees.size(); ++t) {
    const StructuredEdgeTree& tree = trees[t];
    const std::string where = context + ": tree " + std::to_string(t);
    if (tree.size() == 0 || tree.feature.size() != tree.size() || tree.threshold.size() != tree.size() ||
        tree.boundary.size() != tree.size()) {
      throw Error(where + ": node arrays are empty or of different lengths");
    }
    for (size_t n = 0; n < tree.size(); ++n) {
      const int c = tree.child[n];
      if (c != 0 && (c <= static_cast<int>(n) || c + 1 >= static_cast<int>(tree.size()))) {
        throw Error(where + ", node " + std::to_string(n) + ": child index " + std::to_string(c) + " out of range");
      }
      if (c != 0 && (tree.feature[n] < 0 || tree.feature[n] >= features)) {
        throw Error(where + ", node " + std::to_string(n) + ": feature id " + std::to_string(tree.feature[n]) +
                    " outside 0.." + std::to_string(features - 1));
      }
      for (uint16_t b : tree.boundary[n]) {
        if (b >= bins) throw Error(where + ", node " + std::to_string(n) + ": boundary bin " + std::to_string(b) + " out of range");
      }
    }
  }
}

size_t StructuredEdgeForest::TotalNodes() const {
  size_t n = 0;
  for (const auto& t : trees) n += t.size();
  return n;
}

size_t StructuredEdgeForest::TotalLeaves() const {
  size_t n = 0;
  for (const auto& t : trees) n += std::count(t.child.begin(), t.child.end(), 0);
  return n;
}

void StructuredEdgeForest::Save(const std::filesystem::path& path) const {
  Validate("structured edge model '" + path.string() + "'");
  size_t nodes = 0;
  for (const auto& t : trees) nodes = std::max(nodes, t.size());
  cv::FileStorage file(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  file << "options" << "{";
  for (const OptionKey& key : OptionKeys()) file << key.name << options.*(key.field);
  file << "}";
  file << "orgInfo" << "{" << "created" << info.created << "roots" << info.roots
       << "frames" << static_cast<int>(info.frames) << "samplesPerTree" << static_cast<int>(info.samples_per_tree)
       << "seed" << std::to_string(info.seed) << "boundaryTruth" << info.boundary_truth << "treeNodes" << "[:";
  for (const auto& t : trees) file << static_cast<int>(t.size());
  file << "]" << "}";
  // Every tree padded to `nodes` entries: OpenCV finds tree t's root at t * nodes.
  auto write_lists = [&](const char* key, auto&& column) {
    file << key << "[";
    for (const auto& tree : trees) file << column(tree);
    file << "]";
  };
  write_lists("childs", [&](const StructuredEdgeTree& t) {
    std::vector<int> v(nodes, 0);
    for (size_t n = 0; n < t.size(); ++n) v[n] = t.child[n] == 0 ? 0 : t.child[n] + 1;
    return v;
  });
  write_lists("featureIds", [&](const StructuredEdgeTree& t) {
    std::vector<int> v(nodes, 0);
    for (size_t n = 0; n < t.size(); ++n) v[n] = t.child[n] == 0 ? 0 : t.feature[n];
    return v;
  });
  write_lists("thresholds", [&](const StructuredEdgeTree& t) {
    std::vector<float> v(nodes, 0.f);
    for (size_t n = 0; n < t.size(); ++n) v[n] = t.child[n] == 0 ? 0.f : t.threshold[n];
    return v;
  });
  std::vector<int> offsets = {0}, bins;
  for (const auto& tree : trees) {
    for (size_t n = 0; n < nodes; ++n) {
      if (n < tree.size()) bins.insert(bins.end(), tree.boundary[n].begin(), tree.boundary[n].end());
      offsets.push_back(static_cast<int>(bins.size()));
    }
  }
  file << "edgeBoundaries" << "[" << offsets << "]";
  file << "edgeBins" << "[" << bins << "]";
  const std::string text = file.releaseAndGetString();
  WriteFileAtomic(path, EndsWith(path.string(), ".gz") ? Gzip(text, path) : text);
}

StructuredEdgeForest StructuredEdgeForest::Load(const std::filesystem::path& path) {
  const std::string p = path.string();
  if (!std::filesystem::is_regular_file(path)) {
    throw Error("structured edge model '" + p + "': no such file (expected an OpenCV-format model, .yml or .yml.gz)");
  }
  cv::FileStorage file;
  try {
    file.open(p, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw FormatError(p, 0, "not an OpenCV FileStorage file (" + e.err + ")");
  }
  if (!file.isOpened()) throw FormatError(p, 0, "cannot be opened as an OpenCV FileStorage file");
  StructuredEdgeForest forest;
  std::vector<int> tree_nodes;
  const cv::FileNode options = file["options"];
  if (!options.isMap()) throw FormatError(p, "options", "expected a map of forest options");
  for (const OptionKey& key : OptionKeys()) {
    const cv::FileNode node = options[key.name];
    if (!node.isInt()) throw FormatError(p, std::string("options.") + key.name, "expected an integer");
    forest.options.*(key.field) = static_cast<int>(node);
  }
  std::string why;
  if (!forest.options.Check(&why)) throw FormatError(p, "options", why);
  const cv::FileNode info = file["orgInfo"];
  if (info.isMap()) {
    forest.info.created = static_cast<std::string>(info["created"]);
    forest.info.roots = static_cast<std::string>(info["roots"]);
    forest.info.frames = static_cast<size_t>(static_cast<int>(info["frames"]));
    forest.info.samples_per_tree = static_cast<size_t>(static_cast<int>(info["samplesPerTree"]));
    const std::string seed = static_cast<std::string>(info["seed"]);
    forest.info.seed = seed.empty() ? 0 : std::stoull(seed);
    forest.info.boundary_truth = static_cast<std::string>(info["boundaryTruth"]);
    // Each tree's own size (the lists are padded to the largest): trimmed below.
    if (info["treeNodes"].isSeq()) info["treeNodes"] >> tree_nodes;
  }
  const std::vector<int> childs = ReadConcatenated<int>(file, "childs", p);
  const std::vector<int> features = ReadConcatenated<int>(file, "featureIds", p);
  const std::vector<float> thresholds = ReadConcatenated<float>(file, "thresholds", p);
  const std::vector<int> offsets = ReadConcatenated<int>(file, "edgeBoundaries", p);
  const std::vector<int> bins = ReadConcatenated<int>(file, "edgeBins", p);
  const size_t trees = forest.options.trees;
  if (childs.size() % trees != 0 || childs.empty()) {
    throw FormatError(p, "childs", std::to_string(childs.size()) + " nodes do not split into " + std::to_string(trees) + " equal trees");
  }
  const size_t nodes = childs.size() / trees;
  if (features.size() != childs.size()) throw FormatError(p, "featureIds", "expected one entry per node");
  if (thresholds.size() != childs.size()) throw FormatError(p, "thresholds", "expected one entry per node");
  if (offsets.size() < childs.size() + 1) throw FormatError(p, "edgeBoundaries", "expected one offset per node plus one");
  const int inner2 = forest.options.inner_size * forest.options.inner_size;
  forest.trees.resize(trees);
  for (size_t t = 0; t < trees; ++t) {
    StructuredEdgeTree& tree = forest.trees[t];
    tree.child.resize(nodes);
    tree.feature.resize(nodes);
    tree.threshold.resize(nodes);
    tree.boundary.resize(nodes);
    for (size_t n = 0; n < nodes; ++n) {
      const size_t k = t * nodes + n;
      tree.child[n] = childs[k] == 0 ? 0 : childs[k] - 1;
      tree.feature[n] = features[k];
      tree.threshold[n] = thresholds[k];
      const int begin = offsets[k], end = offsets[k + 1];
      if (begin < 0 || end < begin || end > static_cast<int>(bins.size())) {
        throw FormatError(p, "edgeBoundaries", "offsets of node " + std::to_string(k) + " outside edgeBins");
      }
      if (tree.child[n] == 0) {
        for (int b = begin; b < end; ++b) {
          if (bins[b] < 0) throw FormatError(p, "edgeBins", "negative bin at " + std::to_string(b));
          // OpenCV's own models spread bins over output channels: folded to the pixel.
          tree.boundary[n].push_back(static_cast<uint16_t>(bins[b] % inner2));
        }
      }
    }
  }
  if (tree_nodes.size() == trees) {
    for (size_t t = 0; t < trees; ++t) {
      StructuredEdgeTree& tree = forest.trees[t];
      const size_t n = static_cast<size_t>(tree_nodes[t]);
      if (n < 1 || n > nodes) throw FormatError(p, "orgInfo.treeNodes", "tree " + std::to_string(t) + " size out of range");
      tree.child.resize(n);
      tree.feature.resize(n);
      tree.threshold.resize(n);
      tree.boundary.resize(n);
    }
  }
  try {
    forest.Validate("structured edge model '" + p + "'");
  } catch (const Error& e) {
    throw FormatError(p, "childs", e.what());
  }
  return forest;
}

cv::Mat StructuredEdgeForest::PredictDense(const cv::Mat& rgb, bool opencv_channels) const {
  ORG_CHECK(rgb.type() == CV_32FC3) << "structured edges need CV_32FC3 RGB in [0, 1]";
  const StructuredEdgeOptions& o = options;
  const EdgeChannels channels = ComputeEdgeChannels(rgb, o, opencv_channels);
  const int padded_rows = channels.regular.rows * o.shrink, padded_cols = channels.regular.cols * o.shrink;
  const int height = (padded_rows - o.patch_size + o.stride - 1) / o.stride;
  const int width = (padded_cols - o.patch_size + o.stride - 1) / o.stride;
  cv::Mat out(rgb.size(), CV_32F, cv::Scalar(0));
  if (height <= 0 || width <= 0) return out;
  const PatchFeatureIndex index(o, channels.regular.cols);
  const int nte = o.trees_to_evaluate, nt = o.trees, step_cells = o.stride / o.shrink;
  const int ch = o.Channels();
  // Leaves per location and evaluated tree (the traversal is the expensive part).
  std::vector<int> leaves(static_cast<size_t>(height) * width * nte);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const float* reg_row = channels.regular.ptr<float>(i * step_cells);
      const float* ss_row = channels.self_similarity.ptr<float>(i * step_cells);
      for (int j = 0; j < width; ++j) {
        const float* reg = reg_row + static_cast<size_t>(j) * step_cells * ch;
        const float* ss = ss_row + static_cast<size_t>(j) * step_cells * ch;
        for (int k = 0; k < nte; ++k) {
          const StructuredEdgeTree& tree = trees[((i + j) % (2 * nte) + k) % nt];
          leaves[(static_cast<size_t>(i) * width + j) * nte + k] =
              tree.Leaf([&](int id) { return index.Value(reg, ss, id); });
        }
      }
    }
  });
  const float vote = 2.f * o.stride * o.stride / (o.inner_size * o.inner_size) / nte;
  const int inner = o.inner_size;
  // Votes, in stripes of output rows side by side: a stripe takes the
  // locations whose inner patch reaches its rows and adds their votes there
  // only, in the serial loop's (i, j, k) order, so every pixel sums its
  // votes in the same order as one loop would (bit-identical).
  constexpr int kStripes = 4;
  const int stripe_rows = (out.rows + kStripes - 1) / kStripes;
  cv::parallel_for_(cv::Range(0, kStripes), [&](const cv::Range& range) {
    for (int stripe = range.start; stripe < range.end; ++stripe) {
      const int row0 = stripe * stripe_rows, row1 = std::min(out.rows, row0 + stripe_rows);
      const int i0 = std::max(0, (row0 - inner + 1 + o.stride - 1) / o.stride);
      const int i1 = std::min(height, (row1 + o.stride - 1) / o.stride);  // i * stride < row1
      for (int i = i0; i < i1; ++i) {
        for (int j = 0; j < width; ++j) {
          for (int k = 0; k < nte; ++k) {
            const StructuredEdgeTree& tree = trees[((i + j) % (2 * nte) + k) % nt];
            const auto& bins = tree.boundary[leaves[(static_cast<size_t>(i) * width + j) * nte + k]];
            for (uint16_t b : bins) {
              const int row = i * o.stride + b % inner, col = j * o.stride + b / inner;
              if (row >= row0 && row < row1 && col < out.cols) out.at<float>(row, col) += vote;
            }
          }
        }
      }
    }
  }, kStripes);
  return TriangleSmooth(out, 1);
}

}  // namespace org::detect
