#include "capture/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace org {

SerialPort::~SerialPort() { Close(); }

void SerialPort::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SerialPort::Open(const std::string& path, int baud, std::string* why) {
  Close();
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (why) *why = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    if (why) *why = path + " is not a terminal: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = baud == 115200 ? B115200 : baud == 57600 ? B57600 : B9600;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    if (why) *why = "cannot configure " + path + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  ::tcflush(fd, TCIFLUSH);
  fd_ = fd;
  return true;
}

SerialPort::ReadResult SerialPort::Read(std::span<uint8_t> buffer, int timeout_ms, size_t* n) {
  *n = 0;
  if (fd_ < 0) return ReadResult::kDisconnected;
  pollfd pfd{fd_, POLLIN, 0};
  const int r = ::poll(&pfd, 1, timeout_ms);
  if (r < 0) return errno == EINTR ? ReadResult::kTimeout : ReadResult::kDisconnected;
  if (r == 0) return ReadResult::kTimeout;
  if (pfd.revents & POLLIN) {
    const ssize_t got = ::read(fd_, buffer.data(), buffer.size());
    if (got > 0) {
      *n = static_cast<size_t>(got);
      return ReadResult::kData;
    }
    if (got < 0 && (errno == EAGAIN || errno == EINTR)) return ReadResult::kTimeout;
    return ReadResult::kDisconnected;  // 0 or EIO: the other end went away
  }
  if (pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) return ReadResult::kDisconnected;
  return ReadResult::kTimeout;
}

bool SerialPort::Write(std::span<const uint8_t> bytes) {
  if (fd_ < 0) return false;
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd pfd{fd_, POLLOUT, 0};
        if (::poll(&pfd, 1, 100) <= 0) return false;
        continue;
      }
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace org
