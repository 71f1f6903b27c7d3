#pragma once

// `org train edges`: a structured edge forest (structured_edge_trainer.h)
// from the labelled frames of dataset roots, at the detector's working
// resolution.
//
// Boundary truth per frame: the renderer's object-id image where the root
// has one (capture/dataset/object_ids.h: every wall, piece of furniture and
// obstacle its own region, the floor one region), else the label image
// (floor, each obstacle instance, and the rest as one region). Either way
// floor texture, grout, shadows and reflections on the floor are not
// boundaries; the outlines of obstacles and of everything that stands on or
// bounds the floor are.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/progress.h"
#include "detect/structured_edge_trainer.h"

namespace org::detect {

struct EdgeTrainingDataOptions {
  std::string split = "train";  // "" = every split
  int working_width = 640;      // px (0 = full size)
  int every = 1;                // every k-th labelled frame of a sequence
  int max_frames = 0;           // 0 = all
  bool use_object_ids = true;   // object-id images where present
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct EdgeTrainingData {
  std::vector<EdgeTrainingFrame> frames;
  size_t with_object_ids = 0;   // frames whose truth came from object ids
  std::vector<std::string> roots;
};

// The segmentation of one frame at its own size (CV_32S): object ids where
// given (non-empty, CV_16U), else the label values.
cv::Mat BoundaryTruthSegments(const cv::Mat& label, const cv::Mat& object_ids);

// Loads and resizes the labelled frames (images INTER_AREA, ids nearest).
EdgeTrainingData LoadEdgeTrainingData(const std::vector<std::filesystem::path>& inputs,
                                      const EdgeTrainingDataOptions& options);

// The command's body: load, train, save to `output` (.yml or .yml.gz),
// print the summary. Returns the exit code.
int RunTrainEdgesImpl(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& output,
                      const EdgeTrainingDataOptions& data_options, const StructuredEdgeTrainOptions& train_options,
                      std::ostream& out);

}  // namespace org::detect
