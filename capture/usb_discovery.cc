#include "capture/usb_discovery.h"

#include <libusb-1.0/libusb.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace org {
namespace fs = std::filesystem;
namespace {

std::string ReadSysfs(const fs::path& path) {
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  return s;
}

// The tty a USB device's interface is bound to, via /sys/bus/usb/devices/<port>:1.0/ttyUSB*.
std::string TtyOf(const std::string& port_path, const fs::path& sysfs_root = "/sys") {
  std::error_code ec;
  const fs::path iface = sysfs_root / "bus/usb/devices" / (port_path + ":1.0");
  if (!fs::is_directory(iface, ec)) return "";
  for (const auto& e : fs::directory_iterator(iface, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ttyUSB", 0) == 0) return "/dev/" + name;
  }
  return "";
}

int HexOrMinusOne(const std::string& text) {
  try {
    return text.empty() ? -1 : std::stoi(text, nullptr, 16);
  } catch (...) {
    return -1;
  }
}

int IntOr(const std::string& text, int fallback) {
  try {
    return text.empty() ? fallback : std::stoi(text);
  } catch (...) {
    return fallback;
  }
}

}  // namespace

std::vector<UsbSerialDevice> FindFtdiDevicesInSysfs(const fs::path& sysfs_root) {
  std::vector<UsbSerialDevice> out;
  std::error_code ec;
  const fs::path devices = sysfs_root / "bus/usb/devices";
  if (!fs::is_directory(devices, ec)) return out;
  for (const auto& e : fs::directory_iterator(devices, ec)) {
    const std::string port = e.path().filename().string();
    if (port.find(':') != std::string::npos) continue;  // an interface, not a device
    if (HexOrMinusOne(ReadSysfs(e.path() / "idVendor")) != kFtdiVendorId ||
        HexOrMinusOne(ReadSysfs(e.path() / "idProduct")) != kFtdiFt232rProductId)
      continue;
    UsbSerialDevice d;
    d.vendor_id = kFtdiVendorId;
    d.product_id = kFtdiFt232rProductId;
    d.bus = IntOr(ReadSysfs(e.path() / "busnum"), 0);
    d.address = IntOr(ReadSysfs(e.path() / "devnum"), 0);
    d.port_path = port;
    d.serial = ReadSysfs(e.path() / "serial");
    d.product = ReadSysfs(e.path() / "product");
    d.tty = TtyOf(port, sysfs_root);
    if (!d.tty.empty()) d.latency_timer_ms = ReadLatencyTimer(d.tty, sysfs_root).value_or(-1);
    out.push_back(d);
  }
  std::sort(out.begin(), out.end(), [](const UsbSerialDevice& a, const UsbSerialDevice& b) { return a.port_path < b.port_path; });
  return out;
}

std::optional<int> ReadLatencyTimer(const std::string& tty, const fs::path& sysfs_root) {
  const std::string name = fs::path(tty).filename().string();
  const std::string text = ReadSysfs(sysfs_root / "bus/usb-serial/devices" / name / "latency_timer");
  if (text.empty()) return std::nullopt;
  try {
    return std::stoi(text);
  } catch (...) {
    return std::nullopt;
  }
}

std::string LatencyTimerWarning(const UsbSerialDevice& d) {
  if (d.latency_timer_ms < 0 || d.latency_timer_ms == 1) return "";
  const std::string name = fs::path(d.tty).filename().string();
  return "FTDI latency timer of " + d.tty + " is " + std::to_string(d.latency_timer_ms) +
         " ms (1 ms wanted: packets arrive in bursts and their times jitter); fix with: echo 1 | sudo tee "
         "/sys/bus/usb-serial/devices/" + name + "/latency_timer";
}

std::vector<UsbSerialDevice> FindFtdiDevices(std::string* note) {
  std::vector<UsbSerialDevice> out;
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) {
    if (note) *note = "libusb cannot start (no USB access here); listed from sysfs";
    return FindFtdiDevicesInSysfs();
  }
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device* dev = list[i];
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(dev, &desc) != 0) continue;
    if (desc.idVendor != kFtdiVendorId || desc.idProduct != kFtdiFt232rProductId) continue;
    UsbSerialDevice d;
    d.bus = libusb_get_bus_number(dev);
    d.address = libusb_get_device_address(dev);
    d.vendor_id = desc.idVendor;
    d.product_id = desc.idProduct;
    uint8_t ports[8];
    const int np = libusb_get_port_numbers(dev, ports, 8);
    d.port_path = std::to_string(d.bus) + "-";
    for (int p = 0; p < np; ++p) d.port_path += (p ? "." : "") + std::to_string(ports[p]);
    // sysfs needs no permission; libusb_open may.
    const fs::path sys = fs::path("/sys/bus/usb/devices") / d.port_path;
    d.serial = ReadSysfs(sys / "serial");
    d.product = ReadSysfs(sys / "product");
    if (d.serial.empty()) {
      libusb_device_handle* h = nullptr;
      if (libusb_open(dev, &h) == 0) {
        unsigned char text[128];
        if (desc.iSerialNumber && libusb_get_string_descriptor_ascii(h, desc.iSerialNumber, text, sizeof(text)) > 0)
          d.serial = reinterpret_cast<char*>(text);
        if (desc.iProduct && libusb_get_string_descriptor_ascii(h, desc.iProduct, text, sizeof(text)) > 0)
          d.product = reinterpret_cast<char*>(text);
        libusb_close(h);
      } else if (note) {
        *note = "cannot read the serial of USB device " + d.port_path + " (permissions?)";
      }
    }
    d.tty = TtyOf(d.port_path);
    if (!d.tty.empty()) d.latency_timer_ms = ReadLatencyTimer(d.tty).value_or(-1);
    out.push_back(d);
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return out;
}

std::vector<UsbSerialDevice> FindKobukiBases(std::string* note) {
  std::vector<UsbSerialDevice> out;
  for (auto& d : FindFtdiDevices(note))
    if (d.is_kobuki()) out.push_back(d);
  return out;
}

std::string ResolveBaseDevice(const std::string& spec) {
  if (spec != "usb" && spec.rfind("usb:", 0) != 0) return spec;
  const std::string serial = spec.size() > 4 ? spec.substr(4) : "";
  const auto bases = FindKobukiBases();
  for (const auto& b : bases) {
    if ((serial.empty() || b.serial == serial) && !b.tty.empty()) return b.tty;
  }
  return "";
}

}  // namespace org
