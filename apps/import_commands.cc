// org import rosbag: ROS 1 bags (a camera topic and the base's odometry) to
// ORG sequences (capture/rosbag/rosbag_import.h), or a list of what a bag holds.

#include <cstdio>
#include <memory>

#include "apps/command_groups.h"
#include "capture/rosbag/rosbag_import.h"
#include "capture/rosbag/rosbag_list.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::apps {
namespace {

void AddRosbagCommand(CLI::App& group) {
  auto o = std::make_shared<RosbagImportOptions>();
  auto list = std::make_shared<bool>(false);
  CLI::App* cmd = group.add_subcommand(
      "rosbag",
      "Turn ROS 1 bags recorded on a robot into ORG sequences (formats.md s.2), one per bag, numbered\n"
      "from the scene's next free sequence number:\n"
      "  ROOT/image/<split>/<scene>/<seq>/<scene>_<seq>_<frame>_image.png   (8-bit colour PNG)\n"
      "  ROOT/odometry/<split>/<scene>/<scene>_<seq>_odom.txt   (pose interpolated at each image's stamp)\n"
      "  ROOT/timestamp/<split>/<scene>/<scene>_<seq>_ts.txt\n"
      "  ROOT/capture/<split>/<scene>/<scene>_<seq>_manifest.json   (bag, topics, counts, gaps, flagged frames)\n"
      "Images: sensor_msgs/Image (bgr8, rgb8, mono8, bgra8, rgba8, bayer_*8) or sensor_msgs/CompressedImage\n"
      "(jpeg, png). Odometry: nav_msgs/Odometry, or with --tf the odom -> base_footprint (else base_link)\n"
      "transform of /tf. Each image gets the base pose at its header stamp from the recorder's interpolator\n"
      "(linear position, shortest-arc heading; the base taken as planar); an image without odometry within\n"
      "--max-gap on both sides is flagged and left out (counted and listed in the manifest). Without\n"
      "--image-topic/--odom-topic the only topic of each type is used; several are listed and the import stops.\n"
      "Nothing is written unless every bag imports: not a bag, an unreadable index, corrupt data (say where;\n"
      "--skip-corrupt goes on), an unsupported encoding, a missing topic, or odometry that stops before the\n"
      "images are errors. Progress is shown per bag.\n"
      "Examples:\n"
      "  org import rosbag --list run1.bag\n"
      "  org import rosbag run1.bag run2.bag --out data/lab --scene 01_Lab --image-topic /camera/image_raw");
  cmd->add_option("bags", o->bags, "ROS 1 bag files (.bag)")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--list", *list, "Only list each bag's topics, types, message counts, rates and time span");
  cmd->add_option("--out", o->root, "Dataset root to write into (created if missing)");
  cmd->add_option("--scene", o->scene, "Scene name, e.g. 19_TeachingBuilding3_F1Hall");
  cmd->add_option("--split", o->split, "Split: train or test")->capture_default_str();
  cmd->add_option("--image-topic", o->image_topic,
                  "Camera topic (sensor_msgs/Image or CompressedImage); default: the only one");
  cmd->add_option("--odom-topic", o->odom_topic,
                  "Odometry topic (nav_msgs/Odometry; with --tf a tf2_msgs/TFMessage topic, default /tf);\n"
                  "default: the only one");
  cmd->add_flag("--tf", o->tf, "Take the base pose from the odom -> base transform on /tf instead of an Odometry topic");
  cmd->add_option("--odom-frame", o->odom_frame, "With --tf: the odometry frame")->capture_default_str();
  cmd->add_option("--base-frame", o->base_frame, "With --tf: the base frame (default: base_footprint, else base_link)");
  cmd->add_option("--min-travel", o->min_travel_m,
                  "Keep a frame only once the base moved this far (m) since the last kept one, as ORG does")
      ->capture_default_str();
  cmd->add_option("--start", o->start_s, "Skip this many seconds from the bag's start (bag time)")->capture_default_str();
  cmd->add_option("--duration", o->duration_s, "Import this many seconds from --start (0: to the end)")
      ->capture_default_str();
  cmd->add_option("--max-gap", o->max_gap_s,
                  "Largest time (s) from an image to the odometry sample on either side\n"
                  "(0: 4 x the odometry's median period, e.g. 0.08 s at 50 Hz)")
      ->capture_default_str();
  cmd->add_flag("--skip-corrupt", o->skip_corrupt,
                "Leave unreadable messages (corrupt chunks) out, counted in the manifest, instead of stopping");
  cmd->callback([o, list] {
    if (*list) {
      std::printf("%s", RunRosbagListImpl(o->bags).c_str());
      return;
    }
    if (o->root.empty()) throw UsageError("import rosbag: --out ROOT is required (or --list)");
    if (o->scene.empty()) throw UsageError("import rosbag: --scene NAME is required (or --list)");
    o->progress.quiet = GetVerbosity() == Verbosity::kQuiet;
    const RosbagImportSummary s = RunRosbagImportImpl(*o);
    std::printf("%s", s.ToText().c_str());
  });
}

}  // namespace

void AddImportCommands(CLI::App& root) {
  CLI::App* group = root.add_subcommand("import", "Import recordings made with other tools as ORG sequences (rosbag).");
  group->require_subcommand(1);
  AddRosbagCommand(*group);
}

}  // namespace org::apps
