#pragma once

// The local web server behind `org annotate labels` and `org annotate
// ground-pairs` (cpp-httplib; the pages are embedded, web_assets.h).
//
// It serves one dataset root and never leaves it: files are reached only
// through frame indices into the sequences it enumerated at start, or as
// /files/<path below ROOT> checked by root_paths.h (no "..", no absolute
// paths, no symbolic link that resolves outside ROOT). It binds 127.0.0.1
// unless told otherwise, so over SSH one forwards the port
// (ssh -L 8765:127.0.0.1:8765 robot). Images are only ever read.
//
// HTTP API (JSON bodies unless said; errors are 4xx with {"error": "..."}):
//   GET  /                      the page of the mode (labels.html or pairs.html)
//   GET  /web/<name>            an embedded file (web_assets.h)
//   GET  /api/session           mode, frames [{index, name, sequence, width, height, labelled}],
//                               labelled, total (labels) or pairs, output (ground pairs)
//   GET  /api/frames/<i>/image  the frame's image PNG, as on disk
//   GET  /api/frames/<i>/label  the label as width*height raw bytes (404 if none)
//   PUT  /api/frames/<i>/label  body: width*height raw bytes (0 unlabelled, 1 floor,
//                               2.. obstacle ids); written as the frame's label PNG
//                               (formats.md s.2) atomically; saves of one frame are
//                               serialised, and readers see the old or the new file
//   GET  /files/<path>          a regular file below ROOT (read only)
//   GET  /api/pairs             ground pairs so far [[ua, va, ub, vb], ...] (from the output file)
//   PUT  /api/pairs             {"pairs": [[ua, va, ub, vb], ...]}: writes ground_pairs.yaml
//                               (formats.md s.6) with both frames' odometry poses
//   POST /api/homography        {"pairs": [...]} (>= 4): {"H": [9 numbers], "errors": [...], "rms"}
//                               (pair_homography.h)

#include <filesystem>
#include <memory>
#include <string>

#include "annotate/label_stats.h"

namespace org::annotate {

struct AnnotateServerOptions {
  // Address to bind; "0.0.0.0" would expose the tool (and ROOT) to the network.
  std::string host = "127.0.0.1";
  // TCP port; 0 picks a free one (Url() tells which).
  int port = 8765;
  // Larger request bodies are refused with 413 (a 1920x1080 label is ~2 MB).
  size_t max_body_bytes = size_t{64} << 20;
  // Worker threads answering requests.
  int threads = 4;

  bool Check(std::string* why) const;
};

struct LabelSessionOptions {
  std::filesystem::path root;  // dataset root (required)
  SequenceFilter filter;       // which sequences to label (default: all)

  bool Check(std::string* why) const;
};

struct GroundPairsSessionOptions {
  std::filesystem::path root;  // dataset root (required)
  SequenceFilter filter;       // must select exactly one sequence
  int frame_a = 0;             // 1-based frame numbers (as in the file names), different
  int frame_b = 0;
  std::filesystem::path output;  // default: ROOT/ground_pairs.yaml

  bool Check(std::string* why) const;
};

// What a session did, for the command's closing summary.
struct AnnotateServerSummary {
  int labels_saved = 0;
  int pairs_saved = 0;    // times ground_pairs.yaml was written
  int requests_refused = 0;  // answered 4xx
};

class AnnotateServer {
 public:
  // Enumerate the frames (throws org::Error naming the root or frame on problems).
  static std::unique_ptr<AnnotateServer> ForLabels(const LabelSessionOptions& session,
                                                   const AnnotateServerOptions& options);
  static std::unique_ptr<AnnotateServer> ForGroundPairs(const GroundPairsSessionOptions& session,
                                                        const AnnotateServerOptions& options);
  ~AnnotateServer();  // stops the server
  AnnotateServer(const AnnotateServer&) = delete;
  AnnotateServer& operator=(const AnnotateServer&) = delete;

  // Binds (org::Error naming host and port if it cannot) and answers
  // requests on background threads until Stop().
  void Start();
  void Stop();
  // Blocks until Stop() is called from another thread.
  void Wait();
  int port() const;
  // "http://127.0.0.1:<port>/"
  std::string Url() const;
  size_t num_frames() const;
  AnnotateServerSummary Summary() const;

  struct Impl;

 private:
  explicit AnnotateServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace org::annotate
