#include "annotate/annotate_server.h"

#include <httplib.h>

#include <atomic>
#include <charconv>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "annotate/pair_homography.h"
#include "annotate/root_paths.h"
#include "annotate/web_assets.h"
#include "capture/dataset/ground_pairs.h"
#include "capture/dataset/png_info.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::annotate {
namespace fs = std::filesystem;
using nlohmann::json;

bool AnnotateServerOptions::Check(std::string* why) const {
  if (host.empty()) {
    *why = "host: expected an address to bind, e.g. 127.0.0.1";
    return false;
  }
  if (port < 0 || port > 65535) {
    *why = "port: expected 0..65535, got " + std::to_string(port);
    return false;
  }
  if (max_body_bytes < 1024) {
    *why = "max_body_bytes: expected at least 1024";
    return false;
  }
  if (threads < 1 || threads > 64) {
    *why = "threads: expected 1..64";
    return false;
  }
  return true;
}

bool LabelSessionOptions::Check(std::string* why) const {
  if (root.empty()) {
    *why = "root: required (a dataset root, formats.md s.2)";
    return false;
  }
  return true;
}

bool GroundPairsSessionOptions::Check(std::string* why) const {
  if (root.empty()) {
    *why = "root: required (a dataset root, formats.md s.2)";
    return false;
  }
  if (frame_a < 1 || frame_b < 1 || frame_a == frame_b) {
    *why = "frames: expected two different frame numbers >= 1, got " + std::to_string(frame_a) + " and " +
           std::to_string(frame_b);
    return false;
  }
  return true;
}

namespace {

enum class Mode { kLabels, kGroundPairs };

struct ServedFrame {
  SequenceId id;
  int number = 0;
  std::string name;
  fs::path image_path;
  fs::path label_path;
  int width = 0;
  int height = 0;
  OdometryRecord odometry;
};

void SetError(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(json{{"error", message}}.dump(), "application/json");
}

// "12" -> 12; nullopt for anything else (sign, spaces, overflow).
std::optional<size_t> ParseIndex(const std::string& text) {
  size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

bool ReadWholeFile(const fs::path& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return static_cast<bool>(in) || in.eof();
}

// A request path that names a parent or current folder, raw or
// percent-encoded, is refused before routing.
bool HasDotSegment(const std::string& path) {
  std::string lowered;
  for (char c : path) lowered += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* encoded : {"%2e", "%2f", "%5c", "\\", "%00"}) {
    if (lowered.find(encoded) != std::string::npos) return true;
  }
  size_t start = 0;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    const std::string part = path.substr(start, end - start);
    if (part == ".." || part == ".") return true;
    start = end + 1;
  }
  return false;
}

std::vector<GroundPointPair> ParsePairs(const json& body, const ServedFrame& a, const ServedFrame& b,
                                        std::string* why) {
  std::vector<GroundPointPair> pairs;
  if (!body.is_object() || !body.contains("pairs") || !body["pairs"].is_array()) {
    *why = "expected {\"pairs\": [[ua, va, ub, vb], ...]}";
    return {};
  }
  const json& list = body["pairs"];
  if (list.size() > 10000) {
    *why = "too many pairs (" + std::to_string(list.size()) + ", at most 10000)";
    return {};
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const json& p = list[i];
    const std::string at = "pairs[" + std::to_string(i) + "]";
    if (!p.is_array() || p.size() != 4) {
      *why = at + ": expected [ua, va, ub, vb]";
      return {};
    }
    double v[4];
    for (int k = 0; k < 4; ++k) {
      if (!p[k].is_number()) {
        *why = at + ": expected 4 numbers";
        return {};
      }
      v[k] = p[k].get<double>();
      if (!std::isfinite(v[k])) {
        *why = at + ": expected finite numbers";
        return {};
      }
    }
    auto inside = [](double u, double w) { return u >= -0.5 && u <= w - 0.5; };
    if (!inside(v[0], a.width) || !inside(v[1], a.height) || !inside(v[2], b.width) || !inside(v[3], b.height)) {
      *why = at + ": a point lies outside its image (" + std::to_string(a.width) + "x" + std::to_string(a.height) +
             " and " + std::to_string(b.width) + "x" + std::to_string(b.height) + ")";
      return {};
    }
    GroundPointPair pair;
    pair.pixel_a = Eigen::Vector2d(v[0], v[1]);
    pair.pixel_b = Eigen::Vector2d(v[2], v[3]);
    pairs.push_back(pair);
  }
  why->clear();
  return pairs;
}

json PairsJson(const std::vector<GroundPointPair>& pairs) {
  json list = json::array();
  for (const GroundPointPair& p : pairs) list.push_back({p.pixel_a.x(), p.pixel_a.y(), p.pixel_b.x(), p.pixel_b.y()});
  return list;
}

ServedFrame MakeServedFrame(const fs::path& root, const Sequence& seq, size_t i) {
  const Frame& f = seq.frames()[i];
  ServedFrame s;
  s.id = seq.id();
  s.number = f.number;
  s.name = f.name;
  s.image_path = f.image_path;
  s.label_path = seq.paths().LabelPath(f.number);
  s.odometry = f.odometry;
  std::string why;
  const std::optional<PngInfo> info = ReadPngInfo(f.image_path, &why);
  if (!info) throw Error(f.image_path.string() + ": cannot read the PNG header: " + why);
  s.width = info->width;
  s.height = info->height;
  return s;
}

}  // namespace

struct AnnotateServer::Impl {
  Mode mode = Mode::kLabels;
  fs::path root;
  AnnotateServerOptions options;
  std::vector<ServedFrame> frames;
  std::deque<std::mutex> frame_mutexes;  // one per frame: saves of a frame are serialised
  fs::path pairs_output;
  std::mutex pairs_mutex;

  httplib::Server server;
  std::thread thread;
  int bound_port = 0;
  std::atomic<int> labels_saved{0};
  std::atomic<int> pairs_saved{0};
  std::atomic<int> refused{0};
  std::atomic<bool> listen_returned{false};
  std::mutex wait_mutex;
  std::condition_variable wait_cv;
  bool stopped = false;

  // Frame i from a matched path part; sets a 4xx and returns null otherwise.
  const ServedFrame* FrameFor(const std::string& text, httplib::Response& res) {
    const std::optional<size_t> index = ParseIndex(text);
    if (!index) {
      SetError(res, 400, "frame index '" + text + "' is not a number");
      return nullptr;
    }
    if (*index >= frames.size()) {
      SetError(res, 404, "no frame " + text + " (there are " + std::to_string(frames.size()) + ")");
      return nullptr;
    }
    return &frames[*index];
  }

  bool Inside(const fs::path& path, httplib::Response& res) {
    std::string why;
    if (IsInsideRoot(root, path, &why)) return true;
    SetError(res, 403, why);
    return false;
  }

  json SessionJson() {
    json list = json::array();
    int labelled = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      const ServedFrame& f = frames[i];
      std::error_code ec;
      const bool has_label = fs::exists(f.label_path, ec);
      labelled += has_label ? 1 : 0;
      list.push_back({{"index", i},
                      {"name", f.name},
                      {"number", f.number},
                      {"sequence", f.id.ToString()},
                      {"width", f.width},
                      {"height", f.height},
                      {"labelled", has_label}});
    }
    json j{{"mode", mode == Mode::kLabels ? "labels" : "ground-pairs"},
           {"root", root.string()},
           {"frames", list},
           {"labelled", labelled},
           {"total", frames.size()}};
    if (mode == Mode::kGroundPairs) j["output"] = pairs_output.string();
    return j;
  }

  void ServeImage(const httplib::Request& req, httplib::Response& res) {
    const ServedFrame* f = FrameFor(req.matches[1], res);
    if (f == nullptr || !Inside(f->image_path, res)) return;
    std::string bytes;
    if (!ReadWholeFile(f->image_path, &bytes)) return SetError(res, 404, "cannot read " + f->image_path.string());
    res.set_content(bytes, "image/png");
  }

  void ServeLabel(const httplib::Request& req, httplib::Response& res) {
    const ServedFrame* f = FrameFor(req.matches[1], res);
    if (f == nullptr) return;
    std::error_code ec;
    if (!fs::exists(f->label_path, ec)) return SetError(res, 404, f->name + " has no label yet");
    if (!Inside(f->label_path, res)) return;
    std::string bytes;
    if (!ReadWholeFile(f->label_path, &bytes)) return SetError(res, 404, "cannot read " + f->label_path.string());
    const cv::Mat label = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data()),
                                       cv::IMREAD_UNCHANGED);
    if (label.empty() || label.type() != CV_8UC1 || label.cols != f->width || label.rows != f->height) {
      return SetError(res, 409, f->label_path.string() + ": expected an 8-bit single-channel PNG of " +
                                    std::to_string(f->width) + "x" + std::to_string(f->height));
    }
    const cv::Mat packed = label.isContinuous() ? label : label.clone();
    res.set_header("X-Label-Width", std::to_string(f->width));
    res.set_header("X-Label-Height", std::to_string(f->height));
    res.set_content(std::string(reinterpret_cast<const char*>(packed.data), packed.total()),
                    "application/octet-stream");
  }

  void SaveLabel(const httplib::Request& req, httplib::Response& res) {
    const ServedFrame* f = FrameFor(req.matches[1], res);
    if (f == nullptr) return;
    const size_t expected = static_cast<size_t>(f->width) * static_cast<size_t>(f->height);
    if (req.body.size() != expected) {
      return SetError(res, 400, "label body for " + f->name + ": expected " + std::to_string(expected) +
                                    " bytes (" + std::to_string(f->width) + "x" + std::to_string(f->height) +
                                    ", one byte per pixel), got " + std::to_string(req.body.size()));
    }
    if (!Inside(f->label_path, res)) return;
    const cv::Mat label(f->height, f->width, CV_8UC1, const_cast<char*>(req.body.data()));
    {
      std::lock_guard<std::mutex> lock(frame_mutexes[static_cast<size_t>(f - frames.data())]);
      WriteImageAtomic(f->label_path, label);
    }
    labels_saved++;
    Log().debug("saved {}", f->label_path.string());
    res.set_content(json{{"saved", f->label_path.string()}, {"frame", f->name}}.dump(), "application/json");
  }

  void ServeFile(const httplib::Request& req, httplib::Response& res) {
    std::string why;
    const std::optional<fs::path> path = ResolveUnderRoot(root, req.matches[1], &why);
    if (!path) return SetError(res, 403, why);
    std::error_code ec;
    if (!fs::is_regular_file(*path, ec)) return SetError(res, 404, "no file " + std::string(req.matches[1]));
    std::string bytes;
    if (!ReadWholeFile(*path, &bytes)) return SetError(res, 404, "cannot read " + path->string());
    res.set_content(bytes, std::string(MimeTypeFor(path->filename().string())));
  }

  bool ParseJsonBody(const httplib::Request& req, httplib::Response& res, json* body) {
    try {
      *body = json::parse(req.body);
      return true;
    } catch (const json::parse_error& e) {
      SetError(res, 400, std::string("malformed JSON body: ") + e.what());
      return false;
    }
  }

  void ServePairs(httplib::Response& res) {
    json j{{"pairs", json::array()}, {"output", pairs_output.string()}};
    std::error_code ec;
    if (fs::exists(pairs_output, ec)) {
      try {
        const GroundPairs gp = GroundPairs::Read(pairs_output);
        if (gp.image_a.filename() == frames[0].image_path.filename() &&
            gp.image_b.filename() == frames[1].image_path.filename()) {
          j["pairs"] = PairsJson(gp.pairs);
        } else {
          j["note"] = pairs_output.string() + " is for other frames; saving replaces it";
        }
      } catch (const Error& e) {
        j["note"] = std::string("existing file not read: ") + e.what();
      }
    }
    res.set_content(j.dump(), "application/json");
  }

  void SavePairs(const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!ParseJsonBody(req, res, &body)) return;
    std::string why;
    const std::vector<GroundPointPair> pairs = ParsePairs(body, frames[0], frames[1], &why);
    if (!why.empty()) return SetError(res, 400, why);
    GroundPairs gp;
    gp.sequence = root;
    gp.image_a = frames[0].image_path;
    gp.image_b = frames[1].image_path;
    gp.pose_a = frames[0].odometry.odom_from_base;
    gp.pose_b = frames[1].odometry.odom_from_base;
    gp.pairs = pairs;
    {
      std::lock_guard<std::mutex> lock(pairs_mutex);
      gp.Write(pairs_output);
    }
    pairs_saved++;
    Log().info("saved {} pairs to {}", pairs.size(), pairs_output.string());
    res.set_content(json{{"saved", pairs_output.string()}, {"count", pairs.size()}}.dump(), "application/json");
  }

  void FitHomography(const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!ParseJsonBody(req, res, &body)) return;
    std::string why;
    const std::vector<GroundPointPair> pairs = ParsePairs(body, frames[0], frames[1], &why);
    if (!why.empty()) return SetError(res, 400, why);
    const std::optional<PairHomographyFit> fit = FitPairHomography(pairs, &why);
    if (!fit) return SetError(res, 422, why);
    json h = json::array();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) h.push_back(fit->b_from_a(r, c));
    }
    res.set_content(json{{"H", h}, {"errors", fit->transfer_errors}, {"rms", fit->rms}}.dump(), "application/json");
  }

  void Routes() {
    server.new_task_queue = [n = options.threads] { return new httplib::ThreadPool(static_cast<size_t>(n)); };
    server.set_payload_max_length(options.max_body_bytes);
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (req.path.empty() || req.path[0] != '/' || HasDotSegment(req.path) || HasDotSegment(req.target)) {
        SetError(res, 400, "request path '" + req.target + "' is refused: no '..', '.', encoded dots or slashes");
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      refused++;
      if (!res.body.empty()) return;
      std::string message = "request refused with status " + std::to_string(res.status);
      if (res.status == 413) {
        message = "request body larger than the limit of " + std::to_string(options.max_body_bytes) + " bytes";
      } else if (res.status == 404) {
        message = "no such resource: " + req.method + " " + req.path;
      } else if (res.status == 400) {
        message = "malformed request";
      }
      res.set_content(json{{"error", message}}.dump(), "application/json");
    });
    server.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
      std::string what = "unknown error";
      try {
        std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      Log().error("{} {}: {}", req.method, req.path, what);
      SetError(res, 500, what);
    });

    const std::string page = mode == Mode::kLabels ? "labels.html" : "pairs.html";
    server.Get("/", [page](const httplib::Request&, httplib::Response& res) {
      const std::optional<WebAsset> asset = FindWebAsset(page);
      res.set_content(std::string(asset->data), std::string(asset->mime_type));
    });
    server.Get(R"(/web/([^/]+))", [](const httplib::Request& req, httplib::Response& res) {
      const std::optional<WebAsset> asset = FindWebAsset(std::string(req.matches[1]));
      if (!asset) return SetError(res, 404, "no embedded file '" + std::string(req.matches[1]) + "'");
      res.set_header("Cache-Control", "no-cache");
      res.set_content(std::string(asset->data), std::string(asset->mime_type));
    });
    server.Get("/api/session", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(SessionJson().dump(), "application/json");
    });
    server.Get(R"(/api/frames/([^/]+)/image)",
               [this](const httplib::Request& req, httplib::Response& res) { ServeImage(req, res); });
    server.Get(R"(/api/frames/([^/]+)/label)",
               [this](const httplib::Request& req, httplib::Response& res) { ServeLabel(req, res); });
    server.Get(R"(/files/(.+))", [this](const httplib::Request& req, httplib::Response& res) { ServeFile(req, res); });
    if (mode == Mode::kLabels) {
      server.Put(R"(/api/frames/([^/]+)/label)",
                 [this](const httplib::Request& req, httplib::Response& res) { SaveLabel(req, res); });
    } else {
      server.Get("/api/pairs", [this](const httplib::Request&, httplib::Response& res) { ServePairs(res); });
      server.Put("/api/pairs", [this](const httplib::Request& req, httplib::Response& res) { SavePairs(req, res); });
      server.Post("/api/homography",
                  [this](const httplib::Request& req, httplib::Response& res) { FitHomography(req, res); });
    }
  }
};

AnnotateServer::AnnotateServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

AnnotateServer::~AnnotateServer() { Stop(); }

std::unique_ptr<AnnotateServer> AnnotateServer::ForLabels(const LabelSessionOptions& session,
                                                          const AnnotateServerOptions& options) {
  std::string why;
  if (!session.Check(&why) || !options.Check(&why)) throw UsageError(why);
  auto impl = std::make_unique<Impl>();
  impl->mode = Mode::kLabels;
  impl->root = session.root;
  impl->options = options;
  for (const SequenceId& id : SelectSequences(session.root, session.filter)) {
    const Sequence seq = Sequence::Open(session.root, id);
    for (size_t i = 0; i < seq.size(); ++i) impl->frames.push_back(MakeServedFrame(session.root, seq, i));
  }
  if (impl->frames.empty()) throw Error(session.root.string() + ": the selected sequences have no frames");
  impl->frame_mutexes.resize(impl->frames.size());
  impl->Routes();
  return std::unique_ptr<AnnotateServer>(new AnnotateServer(std::move(impl)));
}

std::unique_ptr<AnnotateServer> AnnotateServer::ForGroundPairs(const GroundPairsSessionOptions& session,
                                                               const AnnotateServerOptions& options) {
  std::string why;
  if (!session.Check(&why) || !options.Check(&why)) throw UsageError(why);
  const std::vector<SequenceId> ids = SelectSequences(session.root, session.filter);
  if (ids.size() != 1) {
    throw UsageError(session.root.string() + " has " + std::to_string(ids.size()) +
                     " sequences; choose one with --split, --scene and --seq");
  }
  const Sequence seq = Sequence::Open(session.root, ids[0]);
  auto impl = std::make_unique<Impl>();
  impl->mode = Mode::kGroundPairs;
  impl->root = session.root;
  impl->options = options;
  for (int number : {session.frame_a, session.frame_b}) {
    bool found = false;
    for (size_t i = 0; i < seq.size() && !found; ++i) {
      if (seq.frames()[i].number != number) continue;
      impl->frames.push_back(MakeServedFrame(session.root, seq, i));
      found = true;
    }
    if (!found) {
      throw UsageError(ids[0].ToString() + " has no frame " + std::to_string(number) + " (it has " +
                       std::to_string(seq.size()) + " frames)");
    }
  }
  impl->pairs_output = session.output.empty() ? session.root / "ground_pairs.yaml" : session.output;
  impl->frame_mutexes.resize(impl->frames.size());
  impl->Routes();
  return std::unique_ptr<AnnotateServer>(new AnnotateServer(std::move(impl)));
}

void AnnotateServer::Start() {
  Impl& s = *impl_;
  if (s.options.port == 0) {
    s.bound_port = s.server.bind_to_any_port(s.options.host);
  } else {
    s.bound_port = s.server.bind_to_port(s.options.host, s.options.port) ? s.options.port : -1;
  }
  if (s.bound_port <= 0) {
    throw Error("cannot listen on " + s.options.host + ":" + std::to_string(s.options.port) +
                " (port in use? try --port 0 for any free port)");
  }
  s.listen_returned = false;
  s.thread = std::thread([&s] {
    s.server.listen_after_bind();
    s.listen_returned = true;
  });
  // Stop() only stops a server that is already running: wait for it (or
  // for listen to give up) so that Stop() right after Start() cannot hang.
  while (!s.server.is_running() && !s.listen_returned) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void AnnotateServer::Stop() {
  Impl& s = *impl_;
  if (s.thread.joinable()) {
    s.server.stop();
    s.thread.join();
  }
  {
    std::lock_guard<std::mutex> lock(s.wait_mutex);
    s.stopped = true;
  }
  s.wait_cv.notify_all();
}

void AnnotateServer::Wait() {
  std::unique_lock<std::mutex> lock(impl_->wait_mutex);
  impl_->wait_cv.wait(lock, [this] { return impl_->stopped; });
}

int AnnotateServer::port() const { return impl_->bound_port; }

std::string AnnotateServer::Url() const {
  const std::string host = impl_->options.host == "0.0.0.0" ? "127.0.0.1" : impl_->options.host;
  return "http://" + host + ":" + std::to_string(impl_->bound_port) + "/";
}

size_t AnnotateServer::num_frames() const { return impl_->frames.size(); }

AnnotateServerSummary AnnotateServer::Summary() const {
  return AnnotateServerSummary{impl_->labels_saved.load(), impl_->pairs_saved.load(), impl_->refused.load()};
}

}  // namespace org::annotate
