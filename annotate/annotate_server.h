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
// Who may talk to it. Binding 127.0.0.1 keeps other machines out, but not
// the other pages open in the user's browser: any site can make the browser
// send requests to 127.0.0.1:PORT, and after re-binding its own DNS name to
// 127.0.0.1 it can even read the answers. So every request passes three
// checks before it is routed (request_gate.h), and a refused one gets a 403
// with a JSON error, nothing of ROOT read or written, and its body unread:
//   1. Host must be 127.0.0.1, localhost, [::1], the --host given or an
//      --allow-host name, with the server's port (stops DNS rebinding);
//   2. a request that writes must not carry an Origin (or, without one, a
//      Referer) of another origin (stops cross-site forms and fetches);
//   3. a per-run secret: Url() is http://127.0.0.1:PORT/?token=T, printed
//      by the command as Jupyter does; the page's first load turns ?token=T
//      into an HttpOnly SameSite=Strict cookie named org_annotate_<PORT>,
//      and every route (pages, API, files) needs that cookie or ?token=T.
//      A foreign page cannot know T, so this alone would be enough; 1 and 2
//      are kept because they cost nothing and fail closed on their own.
// Checks 1-3 cannot tell two local users apart on a shared machine beyond
// the secret: the token is printed to the terminal only.
//
// Nothing is lost by a save: before a label PNG or ground_pairs.yaml is
// replaced, the file on disk is copied to ROOT/.org-annotate/history/
// (save_history.h, at most history_versions copies each); the labels page
// lists a frame's versions and restores one, and so does
// `org annotate history`.
//
// HTTP API (JSON bodies unless said; errors are 4xx with {"error": "..."};
// a body of the wrong Content-Type is refused with 415, of the wrong size
// with 400 or 413, each saying what was expected and what came):
//   GET  /?token=T              the page of the mode (labels.html or pairs.html); sets the cookie
//   GET  /web/<name>            an embedded file (web_assets.h)
//   GET  /api/session           mode, frames [{index, name, sequence, width, height, labelled}],
//                               labelled, total (labels) or pairs, output (ground pairs)
//   GET  /api/frames/<i>/image  the frame's image PNG, as on disk
//   GET  /api/frames/<i>/label  the label as width*height raw bytes (404 if none)
//   PUT  /api/frames/<i>/label  body (application/octet-stream): width*height raw bytes (0
//                               unlabelled, 1 floor, 2.. obstacle ids); written as the frame's
//                               label PNG (formats.md s.2) atomically, after keeping the old one;
//                               saves of one frame are serialised, and readers see the old or the
//                               new file
//   GET  /api/frames/<i>/history               {"frame", "versions": [{"id", "bytes"}, ...]}, newest first
//   POST /api/frames/<i>/history/<id>/restore  (no body) the version back as the label, byte
//                               for byte, after keeping the current label
//   GET  /files/<path>          a regular file below ROOT (read only)
//   GET  /api/pairs             ground pairs so far [[ua, va, ub, vb], ...] (from the output file)
//   PUT  /api/pairs             (application/json) {"pairs": [[ua, va, ub, vb], ...]}: writes
//                               ground_pairs.yaml (formats.md s.6) with both frames' odometry
//                               poses, after keeping the old file
//   GET  /api/pairs/history, POST /api/pairs/history/<id>/restore   as for labels
//   POST /api/homography        (application/json) {"pairs": [...]} (>= 4): {"H": [9 numbers],
//                               "errors": [...], "rms"} (pair_homography.h)

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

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
  // Further names the Host header may carry (e.g. the machine's name when
  // binding 0.0.0.0); IPv6 addresses in brackets.
  std::vector<std::string> allow_hosts;
  // The secret the URL carries; empty: a fresh random one (tests set it).
  std::string token;
  // Earlier versions kept per label file and per point-pair file.
  int history_versions = 50;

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
  int restored = 0;       // versions restored from the history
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
  // "http://127.0.0.1:<port>/?token=<secret>": what the user opens.
  std::string Url() const;
  // "http://127.0.0.1:<port>/" (no secret).
  std::string BaseUrl() const;
  const std::string& token() const;
  // The cookie that carries the secret: "org_annotate_<port>".
  std::string CookieName() const;
  size_t num_frames() const;
  AnnotateServerSummary Summary() const;

  struct Impl;

 private:
  explicit AnnotateServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace org::annotate
