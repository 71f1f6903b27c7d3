// org dataset info | check: what is in ORG dataset roots, and whether every
// file keeps its format (capture/dataset/dataset_check.h).

#include <cstdio>
#include <memory>

#include "apps/command_groups.h"
#include "apps/dataset_inputs.h"
#include "capture/dataset/dataset_check.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::apps {
namespace {

void AddInfoCommand(CLI::App& dataset) {
  auto roots = std::make_shared<std::vector<std::string>>();
  auto options = std::make_shared<DatasetInfoOptions>();
  CLI::App* cmd = dataset.add_subcommand(
      "info",
      "Print a table of the sequences in ORG dataset roots: split, scene, sequence, frames, labelled\n"
      "frames, distance travelled by the robot base (m, summed over the odometry rows), duration (s,\n"
      "first to last odometry time) and image size, with a totals row. Exits 1 if a root is missing\n"
      "or a sequence cannot be opened (run 'org dataset check' for every problem).");
  AddDatasetInputs(cmd, "roots", roots.get(), &options->split, "Only this split");
  cmd->callback([roots, options] {
    options->progress.quiet = GetVerbosity() == Verbosity::kQuiet;
    const std::vector<std::filesystem::path> paths(roots->begin(), roots->end());
    const DatasetInfo info = RunDatasetInfoImpl(paths, *options);
    for (const auto& e : info.errors) std::fprintf(stderr, "org dataset info: %s\n", e.c_str());
    for (const auto& s : info.sequences) {
      if (!s.error.empty()) std::fprintf(stderr, "org dataset info: %s: %s\n", s.id.ToString().c_str(), s.error.c_str());
    }
    if (!info.sequences.empty()) std::printf("%s", info.Table().c_str());
    if (!info.ok()) throw Error("dataset info: some roots or sequences could not be read (see above)");
  });
}

void AddCheckCommand(CLI::App& dataset) {
  auto roots = std::make_shared<std::vector<std::string>>();
  auto options = std::make_shared<DatasetCheckOptions>();
  CLI::App* cmd = dataset.add_subcommand(
      "check",
      "Validate every file of ORG dataset roots against formats.md: calibration.yaml; every odometry\n"
      "and timestamp row (column count, numbers, unit quaternions, times not going backwards); every\n"
      "image (decodes, 8-bit, the calibration's camera size); every label (8-bit single channel, the\n"
      "size of its image, belongs to an image); and that names, order and counts agree. Prints EVERY\n"
      "problem as '<file>[:<line>]: <what>', then a summary line. Exits 0 when clean, 1 otherwise.");
  AddDatasetInputs(cmd, "roots", roots.get(), &options->split, "Only this split");
  auto quick = std::make_shared<bool>(false);
  auto no_calibration = std::make_shared<bool>(false);
  auto no_timestamps = std::make_shared<bool>(false);
  cmd->add_flag("--quick", *quick,
                "Read only PNG headers instead of decoding every image (faster; misses truncated pixel data)");
  cmd->add_flag("--no-calibration", *no_calibration,
                "Do not require ROOT/calibration.yaml (a broken one is still reported)");
  cmd->add_flag("--no-timestamps", *no_timestamps, "Do not require timestamp files");
  cmd->callback([roots, options, quick, no_calibration, no_timestamps] {
    options->decode_images = !*quick;
    options->require_calibration = !*no_calibration;
    options->require_timestamps = !*no_timestamps;
    options->progress.quiet = GetVerbosity() == Verbosity::kQuiet;
    const std::vector<std::filesystem::path> paths(roots->begin(), roots->end());
    const DatasetCheckReport report = RunDatasetCheckImpl(paths, *options);
    for (const auto& p : report.problems) std::printf("%s\n", p.c_str());
    std::printf("org dataset check: %s\n", report.Summary().c_str());
    std::fflush(stdout);
    if (!report.ok()) throw Error("dataset check found " + std::to_string(report.problems.size()) + " problem(s)");
  });
}

}  // namespace

void AddDatasetCommands(CLI::App& root) {
  CLI::App* dataset = root.add_subcommand("dataset", "Inspect and validate ORG dataset roots (info, check)");
  dataset->require_subcommand(1);
  AddInfoCommand(*dataset);
  AddCheckCommand(*dataset);
}

}  // namespace org::apps
