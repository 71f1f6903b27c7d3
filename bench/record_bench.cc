// Sustained recording rate of `org record`'s pipeline: the synthetic camera
// (1920x1080 by default) and the pty Kobuki simulator into a SequenceRecorder
// (PNG thread pool, bounded queue, fsync'd images), at increasing frame
// rates. For each rate it reports frames written, frames dropped because the
// writer queue was full, and the achieved rate; the maximum sustained rate
// is the highest with zero drops. Zero drops at 10 fps is the floor.
//
// It also reports the CPU time the whole recorder used per written frame
// (getrusage: camera, encoders, commit, base driver and simulator), which
// does not depend on what else runs on the machine, and the load average, which
// tells how much of the machine the recorder could have.
//
// Usage: record_bench [--seconds S] [--width W] [--height H] [--rates 10,15,20]
//                     [--threads N] [--queue N] [--strategy rle|huffman|default] [--png-level L]
//                     [--no-fsync] [--out DIR]

#include <sys/resource.h>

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

namespace {
// CPU time (user + system) of the whole process so far, s.
double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
}  // namespace

int main(int argc, char** argv) {
  double seconds = 5.0;
  int width = 1920, height = 1080, threads = 0, queue = 16;
  std::string strategy = "rle";
  int level = 1;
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
    else if (a == "--queue") queue = std::atoi(next().c_str());
    else if (a == "--strategy") strategy = next();
    else if (a == "--png-level") level = std::atoi(next().c_str());
    else if (a == "--no-fsync") fsync_images = false;
    else if (a == "--out") out = next();
    else if (a == "--rates") {
      rates.clear();
      std::stringstream ss(next());
      for (std::string r; std::getline(ss, r, ',');) rates.push_back(std::atof(r.c_str()));
    } else {
      std::fprintf(stderr, "usage: record_bench [--seconds S] [--width W] [--height H] [--rates a,b,c] "
                           "[--threads N] [--queue N] [--strategy S] [--png-level L] [--no-fsync] "
                           "[--out DIR]\n");
      return 2;
    }
  }
  org::SetVerbosity(org::Verbosity::kQuiet);
  std::filesystem::remove_all(out);
  std::printf("record_bench: %dx%d, %d encoder threads (0: one per core), queue %d, png level %d strategy %s, "
              "fsync %s, %.1f s per rate, out %s\n",
              width, height, threads, queue, level, strategy.c_str(), fsync_images ? "on" : "off", seconds, out.string().c_str());
  std::printf("%8s %9s %9s %8s %9s %10s %12s %8s\n", "target", "captured", "written", "dropped", "fps", "MB/s",
              "cpu_ms/frame", "load1");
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
    ro.writer.queue_capacity = queue;
    ro.writer.png.strategy = strategy;
    ro.writer.png.zlib_level = level;
    org::KobukiDriverOptions base;
    base.device = sim.device_path();
    org::SequenceRecorder recorder(ro, &camera, base);
    std::atomic<bool> stop{false};
    const double cpu0 = CpuSeconds();
    const org::RecorderSummary s = recorder.Run(stop, nullptr);
    const double cpu = CpuSeconds() - cpu0;
    double load[1] = {0};
    getloadavg(load, 1);
    sim.Stop();
    const auto& st = s.status;
    const double achieved = static_cast<double>(st.frames_written) / st.elapsed_s;
    uint64_t bytes = 0;
    for (const auto& e : std::filesystem::directory_iterator(out / "image/train/bench" / s.id.seq)) bytes += e.file_size();
    std::printf("%8.1f %9llu %9llu %8llu %9.2f %10.1f %12.1f %8.1f\n", fps,
                static_cast<unsigned long long>(st.frames_captured), static_cast<unsigned long long>(st.frames_written),
                static_cast<unsigned long long>(st.dropped_queue_full), achieved, bytes / 1e6 / st.elapsed_s,
                st.frames_written ? 1000.0 * cpu / static_cast<double>(st.frames_written) : 0.0, load[0]);
    std::fflush(stdout);
    if (st.dropped_queue_full == 0 && st.flagged_no_odometry == 0) best = std::max(best, fps);
    std::filesystem::remove_all(out);
  }
  std::printf("max sustained rate with zero drops: %.1f fps (%dx%d)\n", best, width, height);
  return 0;
}
