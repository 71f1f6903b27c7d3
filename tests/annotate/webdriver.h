#pragma once

// A small W3C WebDriver client for the browser tests (tests/annotate/
// *_browser_e2e_test.cc): it starts Debian's chromedriver on a free port of
// 127.0.0.1, opens a headless Chromium session (a fresh profile folder each
// time) and offers what the tests need: navigate, run a script, find and
// click elements, pointer actions at viewport coordinates, key presses and
// screenshots. Protocol: https://www.w3.org/TR/webdriver2/ (JSON over HTTP;
// every answer is {"value": ...}, errors {"value": {"error", "message"}}).
//
// When chromedriver or Chromium is missing, Start() fails with a message
// saying to run scripts/install-deps (these tests must not skip silently).

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <httplib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace org::annotate::testing {

class WebDriver {
 public:
  using json = nlohmann::json;

  ~WebDriver() { Quit(); }

  // Starts chromedriver and a headless session with a viewport of about
  // width x height. Returns an error message, empty on success.
  std::string Start(int width = 1400, int height = 900) {
    const std::string driver = Env("ORG_CHROMEDRIVER", "/usr/bin/chromedriver");
    const std::string browser = Env("ORG_CHROMIUM", "/usr/bin/chromium");
    for (const std::string& path : {driver, browser}) {
      if (::access(path.c_str(), X_OK) != 0) {
        return path + " is missing: the browser tests need Debian's chromium and chromium-driver packages; "
                      "run scripts/install-deps (apt-get install chromium chromium-driver)";
      }
    }
    port_ = FreePort();
    const std::string port_flag = "--port=" + std::to_string(port_);
    pid_ = ::fork();
    if (pid_ == 0) {
      // chromedriver's own chatter goes to /dev/null; failures surface as HTTP errors.
      const int null_fd = ::open("/dev/null", O_WRONLY);
      if (null_fd >= 0) {
        ::dup2(null_fd, 1);
        ::dup2(null_fd, 2);
      }
      ::execl(driver.c_str(), driver.c_str(), port_flag.c_str(), "--allowed-ips=127.0.0.1", nullptr);
      ::_exit(127);
    }
    if (pid_ < 0) return "cannot fork to start " + driver;
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_connection_timeout(2, 0);
    client_->set_read_timeout(90, 0);
    bool up = false;
    for (int i = 0; i < 200 && !up; ++i) {
      const auto r = client_->Get("/status");
      up = r && r->status == 200;
      if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!up) return driver + " did not answer on port " + std::to_string(port_) + " within 20 s";

    profile_ = std::filesystem::temp_directory_path() /
               ("org_chromium_profile_" + std::to_string(::getpid()) + "_" + std::to_string(port_));
    std::filesystem::create_directories(profile_);
    const json args = {"--headless",
                       "--no-sandbox",
                       "--disable-gpu",
                       "--disable-quic",
                       "--no-first-run",
                       "--disable-background-networking",
                       "--disable-component-update",
                       "--disable-sync",
                       "--disable-dev-shm-usage",
                       "--window-size=" + std::to_string(width) + "," + std::to_string(height),
                       "--user-data-dir=" + profile_.string()};
    const json caps = {{"capabilities",
                        {{"alwaysMatch",
                          {{"browserName", "chrome"},
                           {"goog:chromeOptions", {{"binary", browser}, {"args", args}}}}}}}};
    std::string error;
    const json value = Call("POST", "/session", caps, &error);
    if (!error.empty()) return "cannot start a Chromium session: " + error;
    session_ = value.value("sessionId", "");
    if (session_.empty()) return "no sessionId in " + value.dump();
    return "";
  }

  void Quit() {
    if (!session_.empty()) {
      std::string ignored;
      Call("DELETE", "/session/" + session_, json(), &ignored);
      session_.clear();
    }
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    if (!profile_.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(profile_, ec);
      profile_.clear();
    }
  }

  // Session commands: throw std::runtime_error with WebDriver's message on failure.
  void Navigate(const std::string& url) { Session("POST", "/url", {{"url", url}}); }

  json Execute(const std::string& script, const json& args = json::array()) {
    return Session("POST", "/execute/sync", {{"script", script}, {"args", args}});
  }

  // Polls `expression` (a JS expression) until it is truthy; false on timeout.
  bool WaitFor(const std::string& expression, double timeout_s = 15.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      const json v = Execute("return !!(" + expression + ");");
      if (v.is_boolean() && v.get<bool>()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  std::string FindElement(const std::string& css) {
    const json v = Session("POST", "/element", {{"using", "css selector"}, {"value", css}});
    return v.at(kElementKey).get<std::string>();
  }

  void Click(const std::string& css) { Session("POST", "/element/" + FindElement(css) + "/click", json::object()); }

  // Left click at viewport coordinates.
  void ClickAt(double x, double y) {
    PointerActions({Move(x, y), {{"type", "pointerDown"}, {"button", 0}}, {{"type", "pointerUp"}, {"button", 0}}});
  }

  // Left-button drag through `points` (viewport coordinates).
  void Drag(const std::vector<std::pair<double, double>>& points) {
    json steps = json::array();
    steps.push_back(Move(points.front().first, points.front().second));
    steps.push_back({{"type", "pointerDown"}, {"button", 0}});
    for (size_t i = 1; i < points.size(); ++i) steps.push_back(Move(points[i].first, points[i].second, 50));
    steps.push_back({{"type", "pointerUp"}, {"button", 0}});
    PointerActions(steps);
  }

  // Presses keys one after the other; `modifier` (e.g. kControl) is held around them.
  void PressKeys(const std::string& keys, const std::string& modifier = "") {
    json steps = json::array();
    if (!modifier.empty()) steps.push_back({{"type", "keyDown"}, {"value", modifier}});
    for (const std::string& key : SplitUtf8(keys)) {
      steps.push_back({{"type", "keyDown"}, {"value", key}});
      steps.push_back({{"type", "keyUp"}, {"value", key}});
    }
    if (!modifier.empty()) steps.push_back({{"type", "keyUp"}, {"value", modifier}});
    Session("POST", "/actions", {{"actions", {{{"type", "key"}, {"id", "keyboard"}, {"actions", steps}}}}});
    Session("DELETE", "/actions", json());
  }

  // Saves a PNG screenshot of the viewport.
  void Screenshot(const std::filesystem::path& path) {
    const json v = Session("GET", "/screenshot", json());
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << DecodeBase64(v.get<std::string>());
  }

  static constexpr const char* kControl = "\xEE\x80\x89";  // U+E009
  static constexpr const char* kShift = "\xEE\x80\x88";    // U+E008
  static constexpr const char* kEnter = "\xEE\x80\x87";    // U+E007
  static constexpr const char* kArrowRight = "\xEE\x80\x94";  // U+E014

 private:
  static constexpr const char* kElementKey = "element-6066-11e4-a52e-4f735466cecf";

  static std::string Env(const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return v != nullptr && *v != '\0' ? v : fallback;
  }

  static int FreePort() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    socklen_t len = sizeof(addr);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    ::close(fd);
    return ntohs(addr.sin_port);
  }

  static json Move(double x, double y, int duration_ms = 0) {
    return {{"type", "pointerMove"},
            {"duration", duration_ms},
            {"origin", "viewport"},
            {"x", static_cast<int>(std::lround(x))},
            {"y", static_cast<int>(std::lround(y))}};
  }

  void PointerActions(const json& steps) {
    Session("POST", "/actions",
            {{"actions",
              {{{"type", "pointer"}, {"id", "mouse"}, {"parameters", {{"pointerType", "mouse"}}}, {"actions", steps}}}}});
  }

  json Session(const std::string& method, const std::string& path, const json& body) {
    std::string error;
    const json v = Call(method, "/session/" + session_ + path, body, &error);
    if (!error.empty()) throw std::runtime_error("WebDriver " + method + " " + path + ": " + error);
    return v;
  }

  json Call(const std::string& method, const std::string& path, const json& body, std::string* error) {
    error->clear();
    httplib::Result r = method == "GET"      ? client_->Get(path.c_str())
                        : method == "DELETE" ? client_->Delete(path.c_str())
                                             : client_->Post(path.c_str(), body.dump(), "application/json");
    if (!r) {
      *error = "no answer from chromedriver (" + httplib::to_string(r.error()) + ")";
      return json();
    }
    json parsed = json::parse(r->body, nullptr, false);
    if (parsed.is_discarded()) {
      *error = "not JSON: " + r->body.substr(0, 200);
      return json();
    }
    json value = parsed.contains("value") ? parsed["value"] : json();
    if (r->status >= 400) {
      *error = value.is_object() ? value.value("error", "") + ": " + value.value("message", "") : r->body;
      return json();
    }
    return value;
  }

  static std::vector<std::string> SplitUtf8(const std::string& s) {
    std::vector<std::string> out;
    for (size_t i = 0; i < s.size();) {
      const unsigned char c = static_cast<unsigned char>(s[i]);
      const size_t n = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
      out.push_back(s.substr(i, n));
      i += n;
    }
    return out;
  }

  static std::string DecodeBase64(const std::string& in) {
    std::string out;
    int bits = 0, value = 0;
    for (char ch : in) {
      int d;
      if (ch >= 'A' && ch <= 'Z') d = ch - 'A';
      else if (ch >= 'a' && ch <= 'z') d = ch - 'a' + 26;
      else if (ch >= '0' && ch <= '9') d = ch - '0' + 52;
      else if (ch == '+') d = 62;
      else if (ch == '/') d = 63;
      else continue;
      value = (value << 6) | d;
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out += static_cast<char>((value >> bits) & 0xFF);
      }
    }
    return out;
  }

  int port_ = 0;
  pid_t pid_ = -1;
  std::unique_ptr<httplib::Client> client_;
  std::string session_;
  std::filesystem::path profile_;
};

// Where the browser tests put their screenshots: $ORG_ARTIFACTS_DIR, or
// <build dir>/artifacts/annotate (the test binary lives in <build dir>/tests/).
inline std::filesystem::path ArtifactsDir() {
  if (const char* dir = std::getenv("ORG_ARTIFACTS_DIR"); dir != nullptr && *dir != '\0') return dir;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::temp_directory_path() / "org_artifacts" / "annotate";
  return exe.parent_path().parent_path() / "artifacts" / "annotate";
}

}  // namespace org::annotate::testing
