// org record | devices: record ORG sequences from a camera and a Kobuki base
// (capture/record_session.h), and list the devices found.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>

#include "apps/command_groups.h"
#include "capture/record_session.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::apps {
namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop = true; }

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking waits return early
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void AddRecordCommand(CLI::App& root) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* cmd = root.add_subcommand(
      "record",
      "Record an ORG sequence (formats.md s.2) from a camera and a Kobuki base:\n"
      "  ROOT/image/<split>/<scene>/<seq>/<scene>_<seq>_<frame>_image.png\n"
      "  ROOT/odometry/<split>/<scene>/<scene>_<seq>_odom.txt   (pose interpolated at each image's time)\n"
      "  ROOT/timestamp/<split>/<scene>/<scene>_<seq>_ts.txt\n"
      "  ROOT/capture/<split>/<scene>/<scene>_<seq>_manifest.json and _base.txt (devices, clock model,\n"
      "  counters, gaps; every raw base packet).\n"
      "The sequence number is the next free one of the scene unless --seq is given. A live status\n"
      "line shows fps, writer queue, drops (queue full + camera), flagged frames (no odometry on both\n"
      "sides: never written with a stale pose), distance, battery and the base's state. Ctrl-C or\n"
      "SIGTERM stops cleanly: queued frames are written and the manifest is completed.\n"
      "Simulated devices: --camera sim:1920x1080@10 --base sim[:trajectory.yaml] (a Kobuki speaking\n"
      "the real protocol on a pseudo-terminal; see capture/kobuki_simulator.h for the file format),\n"
      "or --simulate for both.");
  cmd->add_option("--camera", o->camera,
                  "Camera: /dev/videoN (V4L2), opencv:<index|file|url>, folder:<dir>, sim[:WxH][@FPS]")
      ->capture_default_str();
  cmd->add_option("--base", o->base,
                  "Kobuki base: serial device (/dev/ttyUSB0, /dev/kobuki), usb (the one Kobuki on USB),\n"
                  "usb:<serial> (e.g. usb:kobuki_A601D8HE), sim or sim:<trajectory.yaml>")
      ->capture_default_str();
  cmd->add_option("--out", o->recorder.root, "Dataset root to write into (created if missing)")->required();
  cmd->add_option("--split", o->recorder.split, "Split: train or test")->capture_default_str();
  cmd->add_option("--scene", o->recorder.scene, "Scene name, e.g. 19_TeachingBuilding3_F1Hall")->required();
  cmd->add_option("--seq", o->recorder.seq, "Sequence number (three digits); default: the next free one");
  cmd->add_option("--max-frames", o->recorder.max_frames, "Stop after this many frames (0: no limit)")
      ->capture_default_str();
  cmd->add_option("--duration", o->recorder.duration_s, "Stop after this many seconds (0: no limit)")
      ->capture_default_str();
  cmd->add_option("--min-travel", o->recorder.min_travel_m,
                  "Keep a frame only once the base moved this far (m) since the last kept one, as ORG does")
      ->capture_default_str();
  cmd->add_option("--width", o->camera_options.width, "Requested image width")->capture_default_str();
  cmd->add_option("--height", o->camera_options.height, "Requested image height")->capture_default_str();
  cmd->add_option("--fps", o->camera_options.fps, "Requested frame rate")->capture_default_str();
  cmd->add_option("--exposure", o->camera_options.exposure,
                  "Manual exposure in device units (-1: lock the current one)")
      ->capture_default_str();
  cmd->add_flag("!--auto-exposure", o->camera_options.lock_exposure,
                "Leave auto exposure on (default: locked, so reflections do not change between frames)");
  cmd->add_option("--heading", o->heading, "Odometry heading from: encoders or gyro")->capture_default_str();
  cmd->add_option("--calibration", o->calibration,
                  "Calibration bundle whose odometry: section overrides the wheel constants\n"
                  "(default: ROOT/calibration.yaml when it exists)");
  cmd->add_option("--threads", o->recorder.writer.threads, "PNG encoder threads (0: one per core)")
      ->capture_default_str();
  cmd->add_option("--queue", o->recorder.writer.queue_capacity,
                  "Frames waiting for an encoder; beyond this frames are dropped (and counted)")
      ->capture_default_str();
  cmd->add_option("--png-compression", o->recorder.writer.png.zlib_level,
                  "PNG zlib level 0..9 (1: fastest that compresses; recorded in the manifest)")
      ->capture_default_str();
  cmd->add_option("--png-strategy", o->recorder.writer.png.strategy,
                  "PNG zlib strategy: rle (fastest), default, filtered or huffman")
      ->capture_default_str();
  cmd->add_flag("!--no-fsync-images", o->recorder.writer.fsync_images,
                "Do not fsync each image before its rename (faster; a power cut may lose the last ones)");
  cmd->add_option("--max-gap", o->recorder.interpolation.max_gap_s,
                  "Largest time (s) from an image to the odometry sample on either side")
      ->capture_default_str();
  auto simulate = std::make_shared<bool>(false);
  cmd->add_flag("--simulate", *simulate, "Shorthand for --camera sim:<width>x<height>@<fps> --base sim");
  cmd->callback([o, simulate] {
    if (*simulate) {
      o->camera = "sim:" + std::to_string(o->camera_options.width) + "x" + std::to_string(o->camera_options.height) +
                  "@" + std::to_string(o->camera_options.fps);
      o->base = "sim";
    }
    InstallStopHandlers();
    const bool tty = ::isatty(STDERR_FILENO) && GetVerbosity() != Verbosity::kQuiet;
    double last_plain = -1e9;
    const RecorderSummary s = RunRecordImpl(*o, g_stop, [&](const RecorderStatus& st) {
      if (GetVerbosity() == Verbosity::kQuiet) return;
      if (tty) {
        std::fprintf(stderr, "\r\033[K%s", st.ToLine().c_str());
      } else if (st.elapsed_s - last_plain >= 5.0 || st.base_silent) {
        std::fprintf(stderr, "%s\n", st.ToLine().c_str());
        last_plain = st.elapsed_s;
      }
      std::fflush(stderr);
    });
    if (tty) std::fprintf(stderr, "\n");
    const RecorderStatus& st = s.status;
    std::printf("recorded %s under %s: %llu frames in %.1f s (%s); dropped %llu (queue full) + %llu (camera); "
                "flagged %llu (no odometry); skipped %llu (min travel); %.2f m travelled\nmanifest: %s\n",
                s.id.ToString().c_str(), o->recorder.root.string().c_str(),
                static_cast<unsigned long long>(st.frames_written), st.elapsed_s, s.stop_reason.c_str(),
                static_cast<unsigned long long>(st.dropped_queue_full), static_cast<unsigned long long>(st.camera_drops),
                static_cast<unsigned long long>(st.flagged_no_odometry),
                static_cast<unsigned long long>(st.skipped_min_travel), st.distance_m, s.manifest_path.string().c_str());
  });
}

void AddDevicesCommand(CLI::App& root) {
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = root.add_subcommand(
      "devices",
      "List the cameras (V4L2 /dev/video* nodes: card, driver, bus) and Kobuki bases (FTDI FT232R\n"
      "0403:6001 on USB: tty, serial kobuki_*, FTDI latency timer, which should be 1 ms) found on\n"
      "this machine, to pass to 'org record --camera ... --base ...'.");
  cmd->add_flag("--json", *json, "Print the list as JSON");
  cmd->callback([json] {
    nlohmann::json report;
    const std::string text = RunDevicesImpl(&report);
    std::printf("%s", *json ? (report.dump(2) + "\n").c_str() : text.c_str());
  });
}

}  // namespace

void AddCaptureCommands(CLI::App& root) {
  AddRecordCommand(root);
  AddDevicesCommand(root);
}

}  // namespace org::apps
