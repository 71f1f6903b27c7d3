#pragma once

// Who may talk to the annotation server (annotate_server.h): the checks every
// request passes before it is routed, as pure functions of its headers so
// that they are unit-tested and fuzzed without a socket.
//
// Three independent locks, because a page open in the same browser can reach
// 127.0.0.1 without the user doing anything:
//  - Host: the request must name the address the server listens on
//    (127.0.0.1, localhost, [::1] or the --host / --allow-host names) with
//    its port. A page that re-binds its own DNS name to 127.0.0.1 (DNS
//    rebinding) sends "Host: evil.example:PORT" and is refused.
//  - Origin: a request that writes (anything but GET/HEAD/OPTIONS) must not
//    come from another origin: its Origin header, or failing that the
//    origin of its Referer, must be http://<allowed host>:<port>. A
//    cross-site form or fetch() always carries its own Origin. A read with
//    a foreign Origin (a cross-site fetch) is refused too; a read's Referer
//    is not looked at (following a link to the printed URL is fine).
//  - Secret: a per-run random token (as Jupyter's): the command prints
//    URL/?token=T; the page's first load turns it into an HttpOnly,
//    SameSite=Strict cookie named for the port, and every route then needs
//    that cookie (or ?token=T, for scripts). Another site cannot read the
//    token from the terminal, so it cannot send it, even if the two locks
//    above were bypassed.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace org::annotate {

// "localhost:8765" -> {"localhost", 8765}; "[::1]:80" -> {"[::1]", 80};
// a Host without a port gets port 80. nullopt when malformed.
struct HostPort {
  std::string host;  // lower case; IPv6 in brackets
  int port = 0;
};
std::optional<HostPort> ParseHostHeader(std::string_view value);

// The origin "scheme://host[:port]" of a Referer URL, or nullopt.
std::optional<std::string> OriginOfUrl(std::string_view url);

// Anything but GET, HEAD and OPTIONS.
bool IsWriteMethod(const std::string& method);

// A random token of 32 hex digits (128 bits) from std::random_device.
std::string NewSecretToken();

// Equal strings, in time that does not depend on where they differ.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// The value of cookie `name` in a Cookie header ("a=1; b=2"), or nullopt.
std::optional<std::string> CookieValue(std::string_view header, std::string_view name);

// A request, as far as the gate looks at it.
struct GateRequest {
  std::string method;        // "GET", "PUT", ...
  std::string host;          // Host header ("" if none)
  std::string origin;        // Origin header ("" if none)
  std::string referer;       // Referer header ("" if none)
  std::string cookie;        // Cookie header ("" if none)
  std::string token_param;   // ?token= ("" if none)
};

class RequestGate {
 public:
  // `hosts`: the names the server answers to (lower case, IPv6 bracketed);
  // `port`: the port it listens on; `token`: the secret (non-empty).
  RequestGate(std::vector<std::string> hosts, int port, std::string token);

  // Empty if the request may go on; otherwise why it is refused (for the
  // JSON error of a 403).
  std::string Check(const GateRequest& request) const;
  // The checks one by one (Check runs all three, in this order).
  std::string CheckHost(const std::string& host) const;
  std::string CheckOrigin(const GateRequest& request) const;
  std::string CheckSecret(const GateRequest& request) const;

  // "org_annotate_<port>": cookies are not kept apart by port, so two servers
  // on one machine must not overwrite each other's.
  std::string CookieName() const;
  // The Set-Cookie value that the page's first load gets.
  std::string SetCookieValue() const;
  bool IsAllowedHost(const HostPort& hp) const;
  const std::string& token() const { return token_; }
  int port() const { return port_; }

 private:
  std::vector<std::string> hosts_;
  int port_ = 0;
  std::string token_;
};

// The hosts a server bound to `bind_host` answers to: 127.0.0.1, localhost,
// [::1], the bound name itself (unless it is a wildcard) and `extra`.
std::vector<std::string> AllowedHosts(const std::string& bind_host, const std::vector<std::string>& extra);

}  // namespace org::annotate
