#pragma once

// A serial device (or pseudo-terminal) in raw mode: 115200 baud, 8 data
// bits, no parity, 1 stop bit, no flow control, no line discipline (termios).
// Reads wait with poll() up to a timeout; a hang-up (USB unplug, pty closed)
// is reported as kDisconnected so the caller can reopen.

#include <cstdint>
#include <span>
#include <string>

namespace org {

class SerialPort {
 public:
  enum class ReadResult { kData, kTimeout, kDisconnected };

  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens and configures `path`; returns false with *why on failure.
  bool Open(const std::string& path, int baud = 115200, std::string* why = nullptr);
  void Close();
  bool is_open() const { return fd_ >= 0; }

  // Reads what is available (up to buffer size) within timeout_ms.
  ReadResult Read(std::span<uint8_t> buffer, int timeout_ms, size_t* n);
  // Writes all bytes; false if the device went away.
  bool Write(std::span<const uint8_t> bytes);

 private:
  int fd_ = -1;
};

}  // namespace org
