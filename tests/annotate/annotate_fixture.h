#pragma once

// Test support for tests/annotate: a tiny ORG-layout dataset written with
// org::SequenceWriter, and small HTTP helpers (cpp-httplib client, raw
// socket requests for what a well-behaved client would never send).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "annotate/annotate_server.h"
#include "capture/dataset/sequence.h"
#include "core/rigid3.h"

// After Eigen: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included later.
#include <httplib.h>

namespace org::annotate::testing {

inline const SequenceId kTestSequence{"train", "01_Hall", "001"};

// Frame k (1-based) of the test sequence: a textured image (so a screenshot
// shows something) and the base at x = 0.1 (k - 1) m, yaw 0.05 (k - 1) rad.
inline cv::Mat TestImage(int width, int height, int k) {
  cv::Mat bgr(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool check = ((x / 16) + (y / 16) + k) % 2 == 0;
      bgr.at<cv::Vec3b>(y, x) = check ? cv::Vec3b(90, 110, 130) : cv::Vec3b(60, 70, 80);
    }
  }
  cv::circle(bgr, {width / 2, height / 2}, std::min(width, height) / 6, cv::Scalar(30, 30, 200), -1);
  return bgr;
}

inline Rigid3 TestPose(int k) { return PlanarPose(0.1 * (k - 1), 0.0, 0.05 * (k - 1)); }

// Writes `frames` frames of width x height under root (the test sequence);
// frames listed in `labelled` get an all-floor label.
inline void WriteTestDataset(const std::filesystem::path& root, int frames, int width, int height,
                             const std::vector<int>& labelled = {}, const SequenceId& id = kTestSequence) {
  SequenceWriter writer(root, id);
  for (int k = 1; k <= frames; ++k) {
    OdometryRecord odom;
    odom.time = 0.1 * k;
    odom.odom_from_base = TestPose(k);
    TimestampRecord ts;
    ts.image_time = 0.1 * k;
    ts.odometry_time = 0.1 * k;
    cv::Mat label;
    if (std::find(labelled.begin(), labelled.end(), k) != labelled.end()) {
      label = cv::Mat(height, width, CV_8UC1, cv::Scalar(kLabelFloor));
    }
    writer.AddFrame(TestImage(width, height, k), odom, ts, label);
  }
  writer.Finish();
}

// Sends `request` as is to 127.0.0.1:port and returns everything the server
// answers until it closes the connection (or 3 s pass).
inline std::string RawRequest(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  timeval tv{3, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string response;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    size_t sent = 0;
    while (sent < request.size()) {
      const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<size_t>(n);
    }
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) break;
      response.append(buf, static_cast<size_t>(n));
      // One whole response (headers and Content-Length bytes) is enough:
      // the server may keep the connection open.
      const size_t end = response.find("\r\n\r\n");
      if (end == std::string::npos) continue;
      std::string headers = response.substr(0, end);
      for (char& c : headers) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const size_t at = headers.find("content-length:");
      const size_t length = at == std::string::npos ? 0 : std::strtoul(headers.c_str() + at + 15, nullptr, 10);
      if (response.size() >= end + 4 + length) break;
    }
  }
  ::close(fd);
  return response;
}

// Headers of a request from the server's own page: its Host, and the
// cookie with the run's secret (each line ends in CRLF).
inline std::string SessionHeaders(const AnnotateServer& server) {
  return "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\nCookie: " + server.CookieName() + "=" +
         server.token() + "\r\n";
}

// A client that sends what the server's page sends: the secret's cookie,
// and the page's Origin (as a browser does on writes).
inline std::unique_ptr<httplib::Client> SessionClient(const AnnotateServer& server) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", server.port());
  client->set_default_headers({{"Cookie", server.CookieName() + "=" + server.token()},
                               {"Origin", "http://127.0.0.1:" + std::to_string(server.port())}});
  return client;
}

// The status code of a raw HTTP response ("HTTP/1.1 404 Not Found" -> 404), -1 if none.
inline int StatusOf(const std::string& response) {
  if (response.rfind("HTTP/1.", 0) != 0 || response.size() < 12) return -1;
  return std::atoi(response.substr(9, 3).c_str());
}

}  // namespace org::annotate::testing
