// Sustained recording rate of `org record`'s pipeline: the synthetic camera
// (1920x1080 by default) and the pty Kobuki simulator into a SequenceRecorder
// (PNG thread pool, bounded queue, fsync'd images), at increasing frame
// rates. For each rate it reports frames written, frames dropped because the
// writer queue was full, and the achieved rate; the maximum sustained rate
// is the highest with zero drops. Zero drops at 10 fps is the floor.
//
// Usage: record_bench [--seconds S] [--width W] [--height H] [--rates 10,15,20]
//                     [--threads N] [--no-fsync] [--out DIR]

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "capture/kobuki_simulator.h"
#include "capture/record_session.h"
#include "capture/sequence_recorder.h"
#include "capture/sim_camera.h"
#include "core/logging.h"

int main(int argc, char** argv) {
  double seconds = 5.0;
  int width = 1920, height = 1080, threads = 2;
  bool fsync_images = true;
  std::vector<double> rates{10, 15, 20, 25, 30, 40};
  std::filesystem::path out = std::filesystem::temp_directory_path() / "org-record-bench";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--seconds") seconds = std::atof(next().c_str());
    else if (a == "--width") width = std::atoi(next().c_str());
    else if (a == "--height") height = std::atoi(next().c_str());
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else if (a == "--no-fsync") fsync_images = false;
    else if (a == "--out") out = next();
    else if (a == "--rates") {
      rates.clear();
      std::stringstream ss(next());
      for (std::string r; std::getline(ss, r, ',');) rates.push_back(std::atof(r.c_str()));
    } else {
      std::fprintf(stderr, "usage: record_bench [--seconds S] [--width W] [--height H] [--rates a,b,c] "
                           "[--threads N] [--no-fsync] [--out DIR]\n");
      return 2;
    }
  }
  org::SetVerbosity(org::Verbosity::kQuiet);
  std::filesystem::remove_all(out);
  std::printf("record_bench: %dx%d, %d encoder threads, fsync %s, %.1f s per rate, out %s\n", width, height, threads,
              fsync_images ? "on" : "off", seconds, out.string().c_str());
  std::printf("%8s %9s %9s %8s %9s %10s\n", "target", "captured", "written", "dropped", "fps", "MB/s");
  double best = 0;
  for (double fps : rates) {
    org::KobukiSimulatorOptions so;
    so.segments = org::DefaultSimTrajectory();
    org::KobukiSimulator sim(so);
    sim.Start();
    org::SimCameraOptions co;
    co.width = width;
    co.height = height;
    co.fps = fps;
    org::SimCamera camera(co);
    org::RecorderOptions ro;
    ro.root = out;
    ro.scene = "bench";
    ro.duration_s = seconds;
    ro.writer.threads = threads;
    ro.writer.fsync_images = fsync_images;
    org::KobukiDriverOptions base;
    base.device = sim.device_path();
    org::SequenceRecorder recorder(ro, &camera, base);
    std::atomic<bool> stop{false};
    const org::RecorderSummary s = recorder.Run(stop, nullptr);
    sim.Stop();
    const auto& st = s.status;
    const double achieved = static_cast<double>(st.frames_written) / st.elapsed_s;
    uint64_t bytes = 0;
    for (const auto& e : std::filesystem::directory_iterator(out / "image/train/bench" / s.id.seq)) bytes += e.file_size();
    std::printf("%8.1f %9llu %9llu %8llu %9.2f %10.1f\n", fps, static_cast<unsigned long long>(st.frames_captured),
                static_cast<unsigned long long>(st.frames_written),
                static_cast<unsigned long long>(st.dropped_queue_full), achieved, bytes / 1e6 / st.elapsed_s);
    std::fflush(stdout);
    if (st.dropped_queue_full == 0 && st.flagged_no_odometry == 0) best = std::max(best, fps);
    std::filesystem::remove_all(out);
  }
  std::printf("max sustained rate with zero drops: %.1f fps (%dx%d)\n", best, width, height);
  return 0;
}
