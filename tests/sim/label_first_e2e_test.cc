// `org sim dataset --label-first`: the first labelled frame moves, so that
// every labelled frame of a driving sequence can have a partner frame.

#include <gtest/gtest.h>

#include "capture/dataset/sequence.h"
#include "sim/dataset_generator.h"
#include "tests/support/test_dir.h"

namespace org::sim {
namespace {

TEST(SimDatasetLabelFirst, LabelsStartAtTheGivenFrame) {
  testing::TestDir dir;
  SimDatasetOptions o;
  o.out = dir.path();
  o.scenes = 1;
  o.sequences = 1;
  o.frames = 7;
  o.label_first = 3;
  o.label_every = 2;
  o.rig.width = 96;
  o.rig.height = 54;
  o.write_object_ids = false;
  o.progress.quiet = true;
  const SimDatasetSummary s = GenerateDataset(o);
  EXPECT_EQ(s.labels, 3);  // frames 3, 5, 7
  const Dataset dataset = Dataset::Open(dir.path());
  const Sequence seq = Sequence::Open(dir.path(), dataset.Sequences("train").at(0));
  std::vector<int> labelled;
  for (const Frame& f : seq.frames()) {
    if (f.label_path) labelled.push_back(f.number);
  }
  EXPECT_EQ(labelled, (std::vector<int>{3, 5, 7}));
  o.label_first = 8;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("label_first"), std::string::npos) << why;
}

}  // namespace
}  // namespace org::sim
