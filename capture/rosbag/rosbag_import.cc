#include "capture/rosbag/rosbag_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "capture/frame_writer.h"
#include "capture/pose_interpolator.h"
#include "capture/rosbag/io/bag_file.h"
#include "capture/rosbag/odometry_track.h"
#include "capture/rosbag/staged_root.h"
#include "capture/rosbag/topic_choice.h"
#include "capture/sequence_recorder.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/fixed_format.h"
#include "core/logging.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace org {
namespace {

// The interpolation bound when not given: 4 odometry periods, i.e. 3 lost
// messages tolerated (the recorder's 0.08 s at the Kobuki's 50 Hz).
constexpr double kGapPeriods = 4.0;
// A span longer than this many periods was interpolated across lost messages.
constexpr double kLostPeriods = 1.5;
// Entries kept in the manifest's lists (the counters count them all).
constexpr size_t kMaxListed = 10000;

std::string Seconds(double s) { return FormatFixed(s, 3) + " s"; }

// Where in a bag: "bag.bag: topic /x, message 12 (bag time 1600000000.123 s, 3.100 s into the bag)".
std::string Where(const rosbag_io::BagSummary& bag, const rosbag_io::MessagePlace& p) {
  return bag.path.string() + ": topic " + p.topic + ", message " + std::to_string(p.index + 1) + " (bag time " +
         FormatFixed(p.bag_time, 3) + " s, " + Seconds(p.bag_time - bag.start_time) + " into the bag)";
}

// Unreadable messages: stops the import at the first (with where it is),
// or with skip_corrupt merges runs of them into spans for the manifest.
class CorruptLog {
 public:
  CorruptLog(const rosbag_io::BagSummary& bag, bool skip) : bag_(bag), skip_(skip) {}

  void Fault(const rosbag_io::ReadFault& f) {
    if (!skip_) {
      throw Error(Where(bag_, f.place) + ": unreadable (corrupt chunk or record: " + f.what +
                  "); nothing was written. --skip-corrupt leaves unreadable messages out and counts them");
    }
    ++messages_;
    if (!in_span_ || spans_.empty()) {
      spans_.push_back({f.place.bag_time, f.place.bag_time, 0, {}, f.what});
      Log().warn("{}: unreadable ({}), skipped", Where(bag_, f.place), f.what);
    }
    Span& s = spans_.back();
    s.start = std::min(s.start, f.place.bag_time);
    s.end = std::max(s.end, f.place.bag_time);
    ++s.messages;
    s.topics.insert(f.place.topic);
    in_span_ = true;
  }
  // A message read fine: the next fault starts a new span.
  void Ok() { in_span_ = false; }
  rosbag_io::FaultHandler Handler() {
    return [this](const rosbag_io::ReadFault& f) { Fault(f); };
  }
  uint64_t messages() const { return messages_; }
  json ToJson() const {
    json spans = json::array();
    for (const Span& s : spans_) {
      spans.push_back({{"bag_time_start", s.start},
                       {"bag_time_end", s.end},
                       {"messages", s.messages},
                       {"topics", std::vector<std::string>(s.topics.begin(), s.topics.end())},
                       {"error", s.what}});
    }
    return spans;
  }

 private:
  struct Span {
    double start, end;
    uint64_t messages;
    std::set<std::string> topics;
    std::string what;
  };
  const rosbag_io::BagSummary& bag_;
  bool skip_;
  bool in_span_ = false;
  uint64_t messages_ = 0;
  std::vector<Span> spans_;
};

// One bag, opened and its topics chosen (before anything is written).
struct BagPlan {
  std::unique_ptr<rosbag_io::BagFile> file;
  std::string image_topic;
  std::string odom_topic;
  rosbag_io::TimeWindow window;
  const rosbag_io::BagSummary& summary() const { return file->summary(); }
};

BagPlan PlanBag(const fs::path& path, const RosbagImportOptions& o) {
  BagPlan plan;
  plan.file = std::make_unique<rosbag_io::BagFile>(path);
  const rosbag_io::BagSummary& s = plan.file->summary();
  plan.image_topic = ChooseTopic(s, o.image_topic, {rosbag_io::kImageType, rosbag_io::kCompressedImageType}, "image",
                                 "--image-topic");
  if (o.tf) {
    plan.odom_topic = ChooseTopic(s, o.odom_topic.empty() ? "/tf" : o.odom_topic, {rosbag_io::kTransformType, rosbag_io::kLegacyTransformType},
                                  "transform", "--odom-topic");
  } else {
    plan.odom_topic = ChooseTopic(s, o.odom_topic, {rosbag_io::kOdometryType}, "odometry", "--odom-topic");
  }
  plan.window.begin = s.start_time + o.start_s;
  if (o.duration_s > 0) plan.window.end = plan.window.begin + o.duration_s;
  if (plan.window.begin > s.end_time) {
    throw UsageError(path.string() + ": --start " + FormatFixed(o.start_s, 3) + " is past the bag's end (" +
                     Seconds(s.end_time - s.start_time) + " long)");
  }
  if (plan.file->Count(plan.image_topic, plan.window) == 0) {
    throw UsageError(path.string() + ": no message on " + plan.image_topic + " in the chosen time window");
  }
  return plan;
}

// The odometry of one bag and what it came from.
struct TrackRead {
  OdometryTrack track;
  double last_bag_time = -std::numeric_limits<double>::infinity();  // of the last message used
  std::string frame_id, child_frame_id;
  uint64_t without_stamp = 0;
};

TrackRead ReadOdometryMessages(const BagPlan& plan, CorruptLog* log) {
  TrackRead r;
  OdometryTrackBuilder builder;
  plan.file->ForEachOdometry(
      plan.odom_topic, {},
      [&](const rosbag_io::OdometryMessage& m, const rosbag_io::MessagePlace& place) {
        log->Ok();
        if (!(m.stamp > 0)) {
          ++r.without_stamp;
          return;
        }
        if (r.frame_id.empty()) {
          r.frame_id = m.frame_id;
          r.child_frame_id = m.child_frame_id;
        }
        builder.Add(m.stamp, m.pose, PlanarTwist{m.vx, m.wz});
        r.last_bag_time = std::max(r.last_bag_time, place.bag_time);
      },
      log->Handler());
  r.track = builder.Build();
  return r;
}

TrackRead ReadTransforms(const BagPlan& plan, const RosbagImportOptions& o, CorruptLog* log) {
  const std::vector<std::string> children =
      o.base_frame.empty() ? std::vector<std::string>{"base_footprint", "base_link"} : std::vector<std::string>{o.base_frame};
  std::map<std::string, OdometryTrackBuilder> builders;
  std::map<std::string, double> last_bag_time;
  std::map<std::string, uint64_t> without_stamp;
  std::set<std::string> pairs_seen;
  plan.file->ForEachTransform(
      plan.odom_topic, {},
      [&](const rosbag_io::TransformMessage& t, const rosbag_io::MessagePlace& place) {
        log->Ok();
        if (pairs_seen.size() < 50) pairs_seen.insert(t.parent + " -> " + t.child);
        if (t.parent != o.odom_frame || std::find(children.begin(), children.end(), t.child) == children.end()) return;
        if (!(t.stamp > 0)) {
          ++without_stamp[t.child];
          return;
        }
        builders[t.child].Add(t.stamp, t.pose);
        last_bag_time[t.child] = std::max(last_bag_time.count(t.child) ? last_bag_time[t.child] : 0.0, place.bag_time);
      },
      log->Handler());
  for (const std::string& child : children) {
    auto it = builders.find(child);
    if (it == builders.end()) continue;
    TrackRead r;
    r.track = it->second.Build();
    r.last_bag_time = last_bag_time[child];
    r.frame_id = o.odom_frame;
    r.child_frame_id = child;
    r.without_stamp = without_stamp[child];
    return r;
  }
  std::string seen;
  for (const std::string& p : pairs_seen) seen += "\n  " + p;
  std::string wanted;
  for (const std::string& c : children) wanted += (wanted.empty() ? "" : " or ") + o.odom_frame + " -> " + c;
  throw UsageError(plan.summary().path.string() + ": no transform " + wanted + " on " + plan.odom_topic +
                   " (--odom-frame, --base-frame); the transforms it has:" + (seen.empty() ? " none" : seen));
}

double ChooseMaxGap(const RosbagImportOptions& o, const OdometryTrack& track) {
  return o.max_gap_s > 0 ? o.max_gap_s : kGapPeriods * track.MedianPeriod();
}

// The error for odometry that ends (bag time) before the images do.
void CheckOdometryCoversImages(const BagPlan& plan, const TrackRead& odom, double max_gap_s) {
  const rosbag_io::BagSummary& s = plan.summary();
  rosbag_io::TimeWindow after = plan.window;
  after.begin = std::max(after.begin, odom.last_bag_time + max_gap_s);
  if (after.begin >= after.end) return;
  const uint64_t late = plan.file->Count(plan.image_topic, after);
  if (late == 0) return;
  const double cut = odom.last_bag_time - plan.window.begin;
  throw Error(s.path.string() + ": the odometry on " + plan.odom_topic + " stops at bag time " +
              FormatFixed(odom.last_bag_time, 3) + " s (" + Seconds(odom.last_bag_time - s.start_time) +
              " into the bag), but " + std::to_string(late) + " images on " + plan.image_topic +
              " come after it; nothing was written. Import up to it with --duration " + FormatFixed(cut, 3) +
              (plan.window.begin > s.start_time ? "" : " (from --start 0)") + ", or fix the recording");
}

// The image frames of one bag: counters and lists for the manifest.
struct FrameCounts {
  uint64_t images = 0, written = 0, before_odometry = 0, after_odometry = 0, in_gap = 0, without_stamp = 0,
           out_of_order = 0, skipped_min_travel = 0, across_lost_odometry = 0;
  uint64_t flagged_no_odometry() const { return before_odometry + after_odometry + in_gap; }
  std::set<std::string> encodings;
  std::string frame_id;
  cv::Size size;
  json flagged = json::array();
};

struct GapCount {
  OdometryGap gap;
  uint64_t frames_flagged = 0;
};

// Counts a flagged frame in the gap that holds `t`.
void CountInGap(std::vector<GapCount>* gaps, double t) {
  auto it = std::upper_bound(gaps->begin(), gaps->end(), t, [](double v, const GapCount& g) { return v < g.gap.start; });
  if (it != gaps->begin() && t <= (it - 1)->gap.end) ++(it - 1)->frames_flagged;
}

// Decodes the bag's images, interpolates their poses and writes the frames.
FrameCounts WriteFrames(const BagPlan& plan, const TrackRead& odom, double max_gap_s, const RosbagImportOptions& o,
                        SequenceWriter* writer, std::vector<GapCount>* gaps, CorruptLog* log) {
  const PoseInterpolator interpolator = MakeTrackInterpolator(odom.track, max_gap_s);
  const double period = odom.track.MedianPeriod();
  FrameCounts c;
  std::optional<PlanarState> last_kept;
  double last_stamp = -std::numeric_limits<double>::infinity();
  auto flag = [&](const rosbag_io::ImageMessage& m, const rosbag_io::MessagePlace& place, const char* reason) {
    if (c.flagged.size() < kMaxListed) {
      c.flagged.push_back({{"image_time", m.stamp}, {"bag_time", place.bag_time}, {"reason", reason}});
    }
  };
  Progress progress("import " + plan.summary().path.filename().string(), plan.file->Count(plan.image_topic, plan.window),
                    o.progress);
  plan.file->ForEachImage(
      plan.image_topic, plan.window,
      [&](const rosbag_io::ImageMessage& m, const rosbag_io::MessagePlace& place) {
        log->Ok();
        progress.Add();
        ++c.images;
        c.encodings.insert(m.encoding);
        if (c.frame_id.empty()) c.frame_id = m.frame_id;
        if (!(m.stamp > 0)) {
          ++c.without_stamp;
          return flag(m, place, "no header stamp");
        }
        if (!(m.stamp > last_stamp)) {
          ++c.out_of_order;
          return flag(m, place, "header stamp not after the previous frame's");
        }
        const PoseQuery q = interpolator.Query(m.stamp);
        switch (q.status) {
          case PoseStatus::kOk: break;
          case PoseStatus::kWaiting: ++c.after_odometry; return flag(m, place, "after the last odometry sample");
          case PoseStatus::kTooOld: ++c.before_odometry; return flag(m, place, "before the first odometry sample");
          case PoseStatus::kGap:
            ++c.in_gap;
            CountInGap(gaps, m.stamp);
            return flag(m, place, "odometry gap: no sample within max_gap_s on both sides");
        }
        if (o.min_travel_m > 0 && last_kept && std::hypot(q.pose.x - last_kept->x, q.pose.y - last_kept->y) < o.min_travel_m) {
          ++c.skipped_min_travel;
          return;
        }
        writer->AddFrame(m.bgr, PlanarOdometryRecord("", m.stamp, q.pose), TimestampRecord{"", m.stamp, m.stamp});
        if (c.written == 0) c.size = m.bgr.size();
        ++c.written;
        if (q.span_s > kLostPeriods * period) ++c.across_lost_odometry;
        last_stamp = m.stamp;
        last_kept = q.pose;
      },
      log->Handler());
  progress.Finish();
  return c;
}

json ManifestOf(const BagPlan& plan, const RosbagImportOptions& o, const SequencePaths& paths, const TrackRead& odom,
                double max_gap_s, const FrameCounts& c, const std::vector<GapCount>& gaps, const CorruptLog& corrupt,
                const std::string& started_utc) {
  const rosbag_io::BagSummary& s = plan.summary();
  const rosbag_io::TopicInfo* image_topic = s.Find(plan.image_topic);
  const rosbag_io::TopicInfo* odom_topic = s.Find(plan.odom_topic);
  json m;
  m["format"] = "org-rosbag-import-manifest/1";
  m["complete"] = true;
  m["sequence"] = {{"split", paths.id.split}, {"scene", paths.id.scene}, {"seq", paths.id.seq}};
  m["started_utc"] = started_utc;
  m["updated_utc"] = IsoTimestampUtc();
  m["source"] = {{"kind", "ros1-bag"},
                 {"bag", fs::absolute(s.path).lexically_normal().string()},
                 {"size_bytes", s.size_bytes},
                 {"bag_start_time", s.start_time},
                 {"bag_end_time", s.end_time},
                 {"messages", s.messages},
                 {"window", {{"start_s", o.start_s}, {"duration_s", o.duration_s},
                             {"bag_time_begin", plan.window.begin},
                             {"bag_time_end", std::isfinite(plan.window.end) ? json(plan.window.end) : json(nullptr)}}}};
  m["time_base"] = {{"written", "ROS header stamps (s) as recorded: images' header.stamp; the pose is interpolated at it"}};
  m["files"] = {{"images", fs::relative(paths.ImageDir(), paths.root).string()},
                {"odometry", fs::relative(paths.OdometryPath(), paths.root).string()},
                {"timestamps", fs::relative(paths.TimestampPath(), paths.root).string()}};
  m["topics"] = {
      {"image", {{"topic", plan.image_topic}, {"type", image_topic->type}, {"messages", image_topic->messages},
                 {"rate_hz", image_topic->RateHz()}, {"encodings", std::vector<std::string>(c.encodings.begin(), c.encodings.end())},
                 {"frame_id", c.frame_id}, {"width", c.size.width}, {"height", c.size.height}}},
      {"odometry", {{"topic", plan.odom_topic}, {"type", odom_topic->type}, {"source", o.tf ? "tf" : "odometry"},
                    {"messages", odom_topic->messages}, {"frame_id", odom.frame_id},
                    {"child_frame_id", odom.child_frame_id}, {"samples", odom.track.samples.size()},
                    {"median_period_s", odom.track.MedianPeriod()}, {"first_time", odom.track.first_time()},
                    {"last_time", odom.track.last_time()}, {"dropped_max_abs_z_m", odom.track.max_abs_z_m},
                    {"dropped_max_tilt_rad", odom.track.max_tilt_rad}}}};
  m["synchronisation"] = {{"method", "pose interpolated at the image's header stamp (capture/pose_interpolator.h: "
                                     "linear position, shortest-arc heading); the base taken as planar (x, y, yaw)"},
                          {"max_gap_s", max_gap_s},
                          {"max_gap_from", o.max_gap_s > 0 ? "--max-gap" : "4 x the odometry's median period"}};
  m["counters"] = {{"images_read", c.images},
                   {"frames_written", c.written},
                   {"frames_flagged_no_odometry", c.flagged_no_odometry()},
                   {"frames_in_odometry_gap", c.in_gap},
                   {"frames_before_odometry", c.before_odometry},
                   {"frames_after_odometry", c.after_odometry},
                   {"frames_without_stamp", c.without_stamp},
                   {"frames_out_of_order", c.out_of_order},
                   {"frames_skipped_min_travel", c.skipped_min_travel},
                   {"frames_across_lost_odometry", c.across_lost_odometry},
                   {"odometry_duplicates", odom.track.duplicates},
                   {"odometry_without_stamp", odom.without_stamp},
                   {"corrupt_messages", corrupt.messages()},
                   {"distance_m", odom.track.samples.empty() ? 0.0 : odom.track.samples.back().distance}};
  json gap_list = json::array();
  for (const GapCount& g : gaps) {
    if (gap_list.size() >= kMaxListed) break;
    gap_list.push_back({{"start", g.gap.start}, {"end", g.gap.end}, {"duration_s", g.gap.end - g.gap.start},
                        {"frames_flagged", g.frames_flagged}});
  }
  m["odometry_gaps"] = gap_list;
  m["corrupt"] = corrupt.ToJson();
  m["flagged_frames"] = c.flagged;
  m["options"] = {{"min_travel_m", o.min_travel_m}, {"skip_corrupt", o.skip_corrupt}, {"tf", o.tf},
                  {"odom_frame", o.odom_frame}, {"base_frame", o.base_frame}};
  return m;
}

std::string SequenceNumber(int n) {
  ORG_CHECK(n >= 1 && n <= 999) << "no free sequence number (" << n << ")";
  char text[8];
  std::snprintf(text, sizeof(text), "%03d", n);
  return text;
}

// Reads one bag and writes its sequence under `staging`.
RosbagImportResult ImportBag(const BagPlan& plan, const RosbagImportOptions& o, const fs::path& staging,
                             const SequenceId& id) {
  const std::string started_utc = IsoTimestampUtc();
  const rosbag_io::BagSummary& s = plan.summary();
  CorruptLog corrupt(s, o.skip_corrupt);
  const TrackRead odom = o.tf ? ReadTransforms(plan, o, &corrupt) : ReadOdometryMessages(plan, &corrupt);
  if (odom.track.samples.size() < 2) {
    throw Error(s.path.string() + ": " + plan.odom_topic + " has " + std::to_string(odom.track.samples.size()) +
                " usable odometry samples, at least 2 are needed to interpolate");
  }
  const double max_gap_s = ChooseMaxGap(o, odom.track);
  CheckOdometryCoversImages(plan, odom, max_gap_s);
  std::vector<GapCount> gaps;
  for (const OdometryGap& g : FindOdometryGaps(odom.track, max_gap_s)) gaps.push_back({g});

  SequenceWriter writer(staging, id);
  const FrameCounts c = WriteFrames(plan, odom, max_gap_s, o, &writer, &gaps, &corrupt);
  if (c.written == 0) {
    throw Error(s.path.string() + ": none of the " + std::to_string(c.images) + " images on " + plan.image_topic +
                " has odometry on both sides within " + FormatFixed(max_gap_s, 3) + " s (before the odometry " +
                std::to_string(c.before_odometry) + ", after it " + std::to_string(c.after_odometry) + ", in gaps " +
                std::to_string(c.in_gap) + ", no stamp " + std::to_string(c.without_stamp) +
                "); are both topics stamped on the same clock?");
  }
  writer.Finish();
  if (c.flagged_no_odometry() > 0) {
    Log().warn("{}: {} frames without odometry on both sides within {} s left out (listed in the manifest)",
               s.path.string(), c.flagged_no_odometry(), FormatFixed(max_gap_s, 3));
  }
  if (odom.track.max_abs_z_m > 0.05 || odom.track.max_tilt_rad > 0.05) {
    Log().warn("{}: the odometry leaves the floor plane (|z| up to {} m, tilt up to {} rad); the base is taken as "
               "planar (x, y, yaw)",
               s.path.string(), FormatFixed(odom.track.max_abs_z_m, 3), FormatFixed(odom.track.max_tilt_rad, 3));
  }
  const SequencePaths staged{staging, id};
  RosbagImportResult r;
  r.bag = s.path;
  r.id = id;
  r.manifest = ManifestOf(plan, o, staged, odom, max_gap_s, c, gaps, corrupt, started_utc);
  WriteFileAtomic(ManifestPath(staged), r.manifest.dump(2) + "\n");
  r.manifest_path = ManifestPath(SequencePaths{o.root, id});
  r.frames_written = c.written;
  r.frames_flagged = c.flagged_no_odometry();
  r.frames_skipped_min_travel = c.skipped_min_travel;
  r.corrupt_messages = corrupt.messages();
  return r;
}

}  // namespace

bool RosbagImportOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (bags.empty()) return fail("no bag given");
  if (root.empty()) return fail("no output root (--out)");
  if (split != "train" && split != "test") return fail("split must be 'train' or 'test', got '" + split + "'");
  if (scene.empty() || scene.find_first_of("/ \t") != std::string::npos)
    return fail("scene must be a non-empty name without '/' or spaces, got '" + scene + "'");
  if (!(min_travel_m >= 0) || !(start_s >= 0) || !(duration_s >= 0) || !(max_gap_s >= 0))
    return fail("--min-travel, --start, --duration and --max-gap must be >= 0");
  if (tf && odom_frame.empty()) return fail("--odom-frame must not be empty");
  if (!tf && !base_frame.empty()) return fail("--base-frame applies only with --tf");
  return true;
}

std::string RosbagImportSummary::ToText() const {
  std::string text;
  for (const RosbagImportResult& r : bags) {
    text += r.bag.string() + " -> " + r.id.ToString() + ": " + std::to_string(r.frames_written) + " frames, " +
            std::to_string(r.frames_flagged) + " flagged (no odometry on both sides), " +
            std::to_string(r.frames_skipped_min_travel) + " skipped (min travel), " +
            std::to_string(r.corrupt_messages) + " corrupt messages skipped\n  manifest: " + r.manifest_path.string() +
            "\n";
  }
  return text;
}

RosbagImportSummary RunRosbagImportImpl(const RosbagImportOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("import rosbag: " + why);
  // Every bag opened and its topics chosen before anything is written.
  std::vector<BagPlan> plans;
  for (const fs::path& bag : options.bags) plans.push_back(PlanBag(bag, options));

  StagedRoot out(options.root);
  const int first = std::stoi(NextSequenceNumber(options.root, options.split, options.scene));
  RosbagImportSummary summary;
  std::vector<SequenceId> ids;
  for (size_t i = 0; i < plans.size(); ++i) {
    const SequenceId id{options.split, options.scene, SequenceNumber(first + static_cast<int>(i))};
    summary.bags.push_back(ImportBag(plans[i], options, out.staging(), id));
    ids.push_back(id);
  }
  out.Commit(ids);
  return summary;
}

}  // namespace org
