#include "annotate/annotate_server.h"

#include <httplib.h>

#include <atomic>
#include <charconv>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "annotate/label_png.h"
#include "annotate/pair_homography.h"
#include "annotate/request_body.h"
#include "annotate/request_gate.h"
#include "annotate/root_paths.h"
#include "annotate/save_history.h"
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
  if (history_versions < 1 || history_versions > 100000) {
    *why = "history_versions: expected 1..100000, got " + std::to_string(history_versions);
    return false;
  }
  for (const std::string& h : allow_hosts) {
    if (!ParseHostHeader(h)) {
      *why = "allow_hosts: '" + h + "' is not a host name or address";
      return false;
    }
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

bool ReadWholeFile(const fs::path& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return static_cast<bool>(in) || in.eof();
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
  std::deque<std::mutex> frame_mutexes;  // one per frame: saves and restores of a frame are serialised
  fs::path pairs_output;
  std::mutex pairs_mutex;
  std::unique_ptr<SaveHistory> history;
  std::string token;                   // the per-run secret
  std::unique_ptr<RequestGate> gate;   // made by Start(), once the port is known

  httplib::Server server;
  std::thread thread;
  int bound_port = 0;
  std::atomic<int> labels_saved{0};
  std::atomic<int> pairs_saved{0};
  std::atomic<int> restored{0};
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
  size_t IndexOf(const ServedFrame* f) const { return static_cast<size_t>(f - frames.data()); }

  bool Inside(const fs::path& path, httplib::Response& res) {
    std::string why;
    if (IsInsideRoot(root, path, &why)) return true;
    SetError(res, 403, why);
    return false;
  }

  // What the body of a write to `path` must be; nullopt for a route that takes none of ours.
  std::optional<BodyRule> BodyRuleFor(const std::string& method, const std::string& path) const {
    static const std::regex label_route(R"(/api/frames/([^/]+)/label)");
    static const std::regex restore_route(R"(/api/(frames/[^/]+|pairs)/history/[^/]+/restore)");
    std::smatch m;
    if (method == "PUT" && mode == Mode::kLabels && std::regex_match(path, m, label_route)) {
      BodyRule rule{"application/octet-stream", "the label: width*height raw bytes, one per pixel", std::nullopt,
                    options.max_body_bytes};
      const std::optional<size_t> index = ParseIndex(m[1]);
      if (index && *index < frames.size()) {
        const ServedFrame& f = frames[*index];
        rule.exact_bytes = static_cast<size_t>(f.width) * static_cast<size_t>(f.height);
        rule.what = "the label of " + f.name + ": " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                    " raw bytes, one per pixel";
      }
      return rule;
    }
    if (method == "POST" && std::regex_match(path, restore_route)) {
      return BodyRule{"", "a restore takes no body", std::nullopt, 0};
    }
    if (mode == Mode::kGroundPairs && ((method == "PUT" && path == "/api/pairs") ||
                                       (method == "POST" && path == "/api/homography"))) {
      return BodyRule{"application/json", "{\"pairs\": [[ua, va, ub, vb], ...]}", std::nullopt,
                      options.max_body_bytes};
    }
    return std::nullopt;
  }

  // Host, Origin, secret, then the body's type and size: a refused request
  // is answered before its body is read, and nothing is read from or
  // written to ROOT for it.
  httplib::Server::HandlerResponse Gate(const httplib::Request& req, httplib::Response& res) {
    auto refuse = [&](int status, const std::string& why) {  // counted as refused by ErrorMessage
      SetError(res, status, why);
      res.set_header("Connection", "close");  // its body, if any, is never read
      Log().debug("refused {} {}: {}", req.method, req.path, why);
      return httplib::Server::HandlerResponse::Handled;
    };
    if (req.path.empty() || req.path[0] != '/' || HasDotSegment(req.path) || HasDotSegment(req.target)) {
      return refuse(400, "request path '" + req.target + "' is refused: no '..', '.', encoded dots or slashes");
    }
    GateRequest g;
    g.method = req.method;
    g.host = req.get_header_value("Host");
    g.origin = req.get_header_value("Origin");
    g.referer = req.get_header_value("Referer");
    g.cookie = req.get_header_value("Cookie");
    g.token_param = req.get_param_value("token");
    if (const std::string why = gate->Check(g); !why.empty()) return refuse(403, why);
    if (IsWriteMethod(req.method)) {
      const std::optional<BodyRule> rule = BodyRuleFor(req.method, req.path);
      if (rule) {
        const bool chunked = req.get_header_value("Transfer-Encoding").find("chunked") != std::string::npos;
        const std::string length_text = req.get_header_value("Content-Length");
        const std::optional<size_t> length = chunked ? std::nullopt : ParseContentLength(length_text);
        if (!chunked && !length_text.empty() && !length) {
          return refuse(400, "Content-Length '" + length_text.substr(0, 40) + "' is not a number of bytes");
        }
        const BodyVerdict verdict = CheckBodyHeaders(*rule, req.get_header_value("Content-Type"), length);
        if (verdict.status != 0) return refuse(verdict.status, verdict.message);
        if (rule->exact_bytes && *rule->exact_bytes > options.max_body_bytes) {
          return refuse(413, rule->what + " needs " + std::to_string(*rule->exact_bytes) +
                                 " bytes, more than the limit of " + std::to_string(options.max_body_bytes) +
                                 " bytes: start the server with a larger --max-body-bytes");
        }
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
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
           {"total", frames.size()},
           {"history_versions", history->max_versions()}};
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
    std::string why;
    const std::optional<cv::Mat> label = DecodeLabelPng(bytes, f->width, f->height, &why);
    if (!label) return SetError(res, 409, f->label_path.string() + ": " + why);
    res.set_header("X-Label-Width", std::to_string(f->width));
    res.set_header("X-Label-Height", std::to_string(f->height));
    res.set_content(std::string(reinterpret_cast<const char*>(label->data), label->total()),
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
    std::optional<SavedVersion> kept;
    {
      std::lock_guard<std::mutex> lock(frame_mutexes[IndexOf(f)]);
      kept = history->Keep(SaveHistory::FrameKey(f->id, f->name), f->label_path);
      WriteImageAtomic(f->label_path, label);
    }
    labels_saved++;
    Log().debug("saved {}", f->label_path.string());
    json j{{"saved", f->label_path.string()}, {"frame", f->name}};
    if (kept) j["kept"] = kept->id;
    res.set_content(j.dump(), "application/json");
  }

  static json VersionsJson(const std::vector<SavedVersion>& versions) {
    json list = json::array();
    for (const SavedVersion& v : versions) list.push_back({{"id", v.id}, {"bytes", v.bytes}});
    return list;
  }

  void ServeLabelHistory(const httplib::Request& req, httplib::Response& res) {
    const ServedFrame* f = FrameFor(req.matches[1], res);
    if (f == nullptr) return;
    const std::string key = SaveHistory::FrameKey(f->id, f->name);
    res.set_content(json{{"frame", f->name}, {"versions", VersionsJson(history->List(key))}}.dump(),
                    "application/json");
  }

  // Puts version `id` back as the frame's label, byte for byte, after
  // keeping the current label like any save does.
  void RestoreLabel(const httplib::Request& req, httplib::Response& res) {
    const ServedFrame* f = FrameFor(req.matches[1], res);
    if (f == nullptr) return;
    const std::string key = SaveHistory::FrameKey(f->id, f->name);
    const std::string id = req.matches[2];
    const std::optional<SavedVersion> version = history->Find(key, id);
    if (!version) return SetError(res, 404, "no saved version '" + id + "' of " + f->name);
    if (!Inside(version->path, res) || !Inside(f->label_path, res)) return;
    std::optional<SavedVersion> kept;
    {
      std::lock_guard<std::mutex> lock(frame_mutexes[IndexOf(f)]);
      std::string bytes;
      if (!ReadWholeFile(version->path, &bytes)) return SetError(res, 404, "cannot read " + version->path.string());
      std::string why;
      if (!DecodeLabelPng(bytes, f->width, f->height, &why)) {
        return SetError(res, 409, version->path.string() + ": " + why);
      }
      kept = history->Keep(key, f->label_path);
      WriteFileAtomic(f->label_path, bytes);
    }
    restored++;
    Log().info("restored {} from {}", f->label_path.string(), version->path.string());
    json j{{"restored", id}, {"saved", f->label_path.string()}, {"frame", f->name}};
    if (kept) j["kept"] = kept->id;
    res.set_content(j.dump(), "application/json");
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
    std::string why;
    std::optional<json> parsed = ParseJsonText(req.body, &why);
    if (!parsed) {
      SetError(res, 400, why);
      return false;
    }
    *body = std::move(*parsed);
    return true;
  }

  std::vector<GroundPointPair> PairsOf(const json& body, std::string* why) const {
    return ParsePairsBody(body, frames[0].width, frames[0].height, frames[1].width, frames[1].height, why);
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
          j["note"] = pairs_output.string() + " is for other frames; saving replaces it (the old file is kept in " +
                      history->Folder(SaveHistory::PairsKey(pairs_output)).string() + ")";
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
    const std::vector<GroundPointPair> pairs = PairsOf(body, &why);
    if (!why.empty()) return SetError(res, 400, why);
    GroundPairs gp;
    gp.sequence = root;
    gp.image_a = frames[0].image_path;
    gp.image_b = frames[1].image_path;
    gp.pose_a = frames[0].odometry.odom_from_base;
    gp.pose_b = frames[1].odometry.odom_from_base;
    gp.pairs = pairs;
    std::optional<SavedVersion> kept;
    {
      std::lock_guard<std::mutex> lock(pairs_mutex);
      kept = history->Keep(SaveHistory::PairsKey(pairs_output), pairs_output);
      gp.Write(pairs_output);
    }
    pairs_saved++;
    Log().info("saved {} pairs to {}", pairs.size(), pairs_output.string());
    json j{{"saved", pairs_output.string()}, {"count", pairs.size()}};
    if (kept) j["kept"] = kept->id;
    res.set_content(j.dump(), "application/json");
  }

  void ServePairsHistory(httplib::Response& res) {
    const std::string key = SaveHistory::PairsKey(pairs_output);
    res.set_content(json{{"output", pairs_output.string()}, {"versions", VersionsJson(history->List(key))}}.dump(),
                    "application/json");
  }

  void RestorePairs(const httplib::Request& req, httplib::Response& res) {
    const std::string key = SaveHistory::PairsKey(pairs_output);
    const std::string id = req.matches[1];
    const std::optional<SavedVersion> version = history->Find(key, id);
    if (!version) return SetError(res, 404, "no saved version '" + id + "' of " + pairs_output.string());
    if (!Inside(version->path, res)) return;
    std::optional<SavedVersion> kept;
    {
      std::lock_guard<std::mutex> lock(pairs_mutex);
      std::string bytes;
      if (!ReadWholeFile(version->path, &bytes)) return SetError(res, 404, "cannot read " + version->path.string());
      kept = history->Keep(key, pairs_output);
      WriteFileAtomic(pairs_output, bytes);
    }
    restored++;
    json j{{"restored", id}, {"saved", pairs_output.string()}};
    if (kept) j["kept"] = kept->id;
    res.set_content(j.dump(), "application/json");
  }

  void FitHomography(const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!ParseJsonBody(req, res, &body)) return;
    std::string why;
    const std::vector<GroundPointPair> pairs = PairsOf(body, &why);
    if (!why.empty()) return SetError(res, 400, why);
    const std::optional<PairHomographyFit> fit = FitPairHomography(pairs, &why);
    if (!fit) return SetError(res, 422, why);
    json h = json::array();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) h.push_back(fit->b_from_a(r, c));
    }
    res.set_content(json{{"H", h}, {"errors", fit->transfer_errors}, {"rms", fit->rms}}.dump(), "application/json");
  }

  void ErrorMessage(const httplib::Request& req, httplib::Response& res) {
    refused++;
    if (!res.body.empty()) return;
    std::string message = "request refused with status " + std::to_string(res.status);
    const std::string length = req.get_header_value("Content-Length");
    const std::string type = req.get_header_value("Content-Type");
    if (res.status == 413 && MediaType(type) == "application/x-www-form-urlencoded") {
      message = "expected another Content-Type than application/x-www-form-urlencoded (the server library reads "
                "at most 8192 bytes of a form); got " +
                (length.empty() ? std::string("a chunked body") : length + " bytes");
    } else if (res.status == 413) {
      message = "request body larger than the limit of " + std::to_string(options.max_body_bytes) +
                " bytes (--max-body-bytes): got " +
                (length.empty() ? std::string("a chunked body above it") : "Content-Length " + length);
    } else if (res.status == 404) {
      message = "no such resource: " + req.method + " " + req.path;
    } else if (res.status == 400) {
      message = "malformed request";
    }
    res.set_content(json{{"error", message}}.dump(), "application/json");
  }

  void ServePage(const std::string& page, const httplib::Request& req, httplib::Response& res) {
    const std::optional<WebAsset> asset = FindWebAsset(page);
    // The first load carries ?token=: from then on the cookie does (the page drops the token from the address).
    if (ConstantTimeEquals(req.get_param_value("token"), token)) res.set_header("Set-Cookie", gate->SetCookieValue());
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::string(asset->data), std::string(asset->mime_type));
  }

  void Routes() {
    server.new_task_queue = [n = options.threads] { return new httplib::ThreadPool(static_cast<size_t>(n)); };
    server.set_payload_max_length(options.max_body_bytes);
    server.set_pre_routing_handler(
        [this](const httplib::Request& req, httplib::Response& res) { return Gate(req, res); });
    server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) { ErrorMessage(req, res); });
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
    server.Get("/", [this, page](const httplib::Request& req, httplib::Response& res) { ServePage(page, req, res); });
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
      server.Get(R"(/api/frames/([^/]+)/history)",
                 [this](const httplib::Request& req, httplib::Response& res) { ServeLabelHistory(req, res); });
      server.Post(R"(/api/frames/([^/]+)/history/([^/]+)/restore)",
                  [this](const httplib::Request& req, httplib::Response& res) { RestoreLabel(req, res); });
    } else {
      server.Get("/api/pairs", [this](const httplib::Request&, httplib::Response& res) { ServePairs(res); });
      server.Put("/api/pairs", [this](const httplib::Request& req, httplib::Response& res) { SavePairs(req, res); });
      server.Get("/api/pairs/history",
                 [this](const httplib::Request&, httplib::Response& res) { ServePairsHistory(res); });
      server.Post(R"(/api/pairs/history/([^/]+)/restore)",
                  [this](const httplib::Request& req, httplib::Response& res) { RestorePairs(req, res); });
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
  impl->history = std::make_unique<SaveHistory>(session.root, options.history_versions);
  impl->token = options.token.empty() ? NewSecretToken() : options.token;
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
  impl->history = std::make_unique<SaveHistory>(session.root, options.history_versions);
  impl->token = options.token.empty() ? NewSecretToken() : options.token;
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
  s.gate = std::make_unique<RequestGate>(AllowedHosts(s.options.host, s.options.allow_hosts), s.bound_port, s.token);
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

std::string AnnotateServer::BaseUrl() const {
  std::string host = impl_->options.host;
  if (host == "0.0.0.0" || host == "::" || host == "[::]") host = "127.0.0.1";
  if (host.find(':') != std::string::npos && host.front() != '[') host = "[" + host + "]";
  return "http://" + host + ":" + std::to_string(impl_->bound_port) + "/";
}

std::string AnnotateServer::Url() const { return BaseUrl() + "?token=" + impl_->token; }

const std::string& AnnotateServer::token() const { return impl_->token; }

std::string AnnotateServer::CookieName() const { return "org_annotate_" + std::to_string(impl_->bound_port); }

size_t AnnotateServer::num_frames() const { return impl_->frames.size(); }

AnnotateServerSummary AnnotateServer::Summary() const {
  return AnnotateServerSummary{impl_->labels_saved.load(), impl_->pairs_saved.load(), impl_->restored.load(),
                               impl_->refused.load()};
}

}  // namespace org::annotate
