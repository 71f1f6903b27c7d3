#include "annotate/request_gate.h"

#include <algorithm>
#include <charconv>
#include <random>

namespace org::annotate {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A host name or IPv4 address: letters, digits, '-', '.', nothing else.
bool IsPlainHostName(std::string_view s) {
  if (s.empty() || s.size() > 253) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.';
  });
}

// Host as it appears in a URL or Host header: IPv6 gets brackets.
std::string UrlHost(const std::string& host) {
  if (host.find(':') != std::string::npos && host.front() != '[') return "[" + host + "]";
  return host;
}

}  // namespace

bool IsWriteMethod(const std::string& method) { return method != "GET" && method != "HEAD" && method != "OPTIONS"; }

std::optional<HostPort> ParseHostHeader(std::string_view value) {
  value = Trim(value);
  HostPort hp;
  std::string_view port_text;
  if (!value.empty() && value.front() == '[') {
    const size_t close = value.find(']');
    if (close == std::string_view::npos || close < 2) return std::nullopt;
    const std::string_view inside = value.substr(1, close - 1);
    if (!std::all_of(inside.begin(), inside.end(), [](char c) {
          return std::isxdigit(static_cast<unsigned char>(c)) || c == ':' || c == '.';
        })) {
      return std::nullopt;
    }
    hp.host = Lower(value.substr(0, close + 1));
    const std::string_view rest = value.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') return std::nullopt;
      port_text = rest.substr(1);
      if (port_text.empty()) return std::nullopt;
    }
  } else {
    const size_t colon = value.find(':');
    const std::string_view name = value.substr(0, colon);
    if (!IsPlainHostName(name)) return std::nullopt;
    hp.host = Lower(name);
    if (colon != std::string_view::npos) {
      port_text = value.substr(colon + 1);
      if (port_text.empty()) return std::nullopt;
    }
  }
  hp.port = 80;
  if (!port_text.empty()) {
    if (port_text.size() > 5) return std::nullopt;
    int port = 0;
    const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (ec != std::errc() || end != port_text.data() + port_text.size() || port < 1 || port > 65535) {
      return std::nullopt;
    }
    hp.port = port;
  }
  return hp;
}

std::optional<std::string> OriginOfUrl(std::string_view url) {
  const size_t scheme_end = url.find("://");
  if (scheme_end == std::string_view::npos || scheme_end == 0) return std::nullopt;
  const size_t authority_end = url.find_first_of("/?#", scheme_end + 3);
  const std::string_view origin = url.substr(0, authority_end);
  if (origin.size() == scheme_end + 3) return std::nullopt;
  return Lower(origin);
}

std::string NewSecretToken() {
  std::random_device device;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 4; ++i) {
    uint32_t word = device();
    for (int k = 0; k < 8; ++k, word >>= 4) token += kHex[word & 15u];
  }
  return token;
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::optional<std::string> CookieValue(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const size_t semi = header.find(';');
    const std::string_view part = Trim(header.substr(0, semi));
    const size_t eq = part.find('=');
    if (eq != std::string_view::npos && Trim(part.substr(0, eq)) == name) {
      std::string_view value = Trim(part.substr(eq + 1));
      if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
      return std::string(value);
    }
    if (semi == std::string_view::npos) break;
    header.remove_prefix(semi + 1);
  }
  return std::nullopt;
}

RequestGate::RequestGate(std::vector<std::string> hosts, int port, std::string token)
    : hosts_(std::move(hosts)), port_(port), token_(std::move(token)) {}

bool RequestGate::IsAllowedHost(const HostPort& hp) const {
  return hp.port == port_ && std::find(hosts_.begin(), hosts_.end(), hp.host) != hosts_.end();
}

std::string RequestGate::CheckHost(const std::string& host) const {
  const std::optional<HostPort> hp = ParseHostHeader(host);
  if (hp && IsAllowedHost(*hp)) return "";
  std::string names;
  for (const std::string& h : hosts_) names += (names.empty() ? "" : ", ") + h + ":" + std::to_string(port_);
  return "Host '" + host.substr(0, 100) + "' is refused: this server answers only to " + names +
         " (a page of another site that resolves its name to this machine is refused; see --allow-host)";
}

std::string RequestGate::CheckOrigin(const GateRequest& request) const {
  std::string origin = Lower(Trim(request.origin));
  std::string from = "Origin";
  if (origin.empty() && !IsWriteMethod(request.method)) return "";
  if (origin.empty() && !request.referer.empty()) {
    from = "Referer";
    origin = OriginOfUrl(request.referer).value_or("(malformed) " + request.referer.substr(0, 100));
  }
  if (origin.empty()) return "";  // not from a browser page; the secret still decides
  const std::string prefix = "http://";
  if (origin.rfind(prefix, 0) == 0) {
    const std::optional<HostPort> hp = ParseHostHeader(std::string_view(origin).substr(prefix.size()));
    if (hp && IsAllowedHost(*hp)) return "";
  }
  return request.method + " from " + from + " '" + origin.substr(0, 100) +
         "' is refused: only this server's own page (http://127.0.0.1:" + std::to_string(port_) +
         " or another of its names) may " + (IsWriteMethod(request.method) ? "write" : "ask");
}

std::string RequestGate::CheckSecret(const GateRequest& request) const {
  const std::optional<std::string> cookie = CookieValue(request.cookie, CookieName());
  if (cookie && ConstantTimeEquals(*cookie, token_)) return "";
  if (!request.token_param.empty() && ConstantTimeEquals(request.token_param, token_)) return "";
  const bool wrong = cookie.has_value() || !request.token_param.empty();
  return std::string(wrong ? "wrong" : "missing") +
         " secret token: open the URL that `org annotate` printed (it ends in /?token=...); scripts may add "
         "?token=... to any URL";
}

std::string RequestGate::Check(const GateRequest& request) const {
  std::string why = CheckHost(request.host);
  if (why.empty()) why = CheckOrigin(request);
  if (why.empty()) why = CheckSecret(request);
  return why;
}

std::string RequestGate::CookieName() const { return "org_annotate_" + std::to_string(port_); }

std::string RequestGate::SetCookieValue() const {
  return CookieName() + "=" + token_ + "; Path=/; HttpOnly; SameSite=Strict";
}

std::vector<std::string> AllowedHosts(const std::string& bind_host, const std::vector<std::string>& extra) {
  std::vector<std::string> hosts = {"127.0.0.1", "localhost", "[::1]"};
  auto add = [&hosts](const std::string& h) {
    if (h.empty() || h == "0.0.0.0" || h == "::" || h == "[::]") return;
    const std::string name = Lower(UrlHost(h));
    if (std::find(hosts.begin(), hosts.end(), name) == hosts.end()) hosts.push_back(name);
  };
  add(bind_host);
  for (const std::string& h : extra) add(h);
  return hosts;
}

}  // namespace org::annotate
