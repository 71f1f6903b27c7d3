#pragma once

// Finding Kobuki bases on USB. The base talks through an FTDI FT232R
// (vendor 0x0403, product 0x6001) whose serial string Yujin programs as
// "kobuki_XXXXXXXX"; the kernel's ftdi_sio driver makes it /dev/ttyUSBn
// (udev rules often add /dev/kobuki). libusb enumerates the devices by id;
// sysfs maps each to its tty and holds the FTDI latency timer, which must
// be 1 ms (the default 16 ms batches the 50 Hz packets and adds jitter to
// their arrival times):  echo 1 > /sys/bus/usb-serial/devices/ttyUSB0/latency_timer

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace org {

inline constexpr int kFtdiVendorId = 0x0403;
inline constexpr int kFtdiFt232rProductId = 0x6001;

struct UsbSerialDevice {
  int bus = 0, address = 0;
  int vendor_id = 0, product_id = 0;
  std::string port_path;    // sysfs name, e.g. "1-2.3"
  std::string serial;       // e.g. "kobuki_A601D8HE" (empty if unreadable)
  std::string product;      // e.g. "FT232R USB UART"
  std::string tty;          // e.g. "/dev/ttyUSB0" (empty if no driver bound)
  int latency_timer_ms = -1;  // -1: unknown
  bool is_kobuki() const { return serial.rfind("kobuki_", 0) == 0; }
};

// Every FTDI FT232R on the bus (Kobuki or not); `note` receives why the list
// may be incomplete (libusb unavailable, no permission to read a serial).
std::vector<UsbSerialDevice> FindFtdiDevices(std::string* note = nullptr);
// Only those whose serial starts with "kobuki_".
std::vector<UsbSerialDevice> FindKobukiBases(std::string* note = nullptr);
// The same from sysfs alone (no libusb; what the kernel enumerated):
// <sysfs_root>/bus/usb/devices/<port>/{idVendor,idProduct,busnum,devnum,
// serial,product}, the tty under <port>:1.0/ttyUSB*, the latency timer under
// bus/usb-serial/devices/<tty>/. FindFtdiDevices falls back to it when libusb
// cannot start; tests point it at a fake tree.
std::vector<UsbSerialDevice> FindFtdiDevicesInSysfs(const std::filesystem::path& sysfs_root = "/sys");
// The FTDI latency timer of a tty (/dev/ttyUSB0 or ttyUSB0), from sysfs.
std::optional<int> ReadLatencyTimer(const std::string& tty, const std::filesystem::path& sysfs_root = "/sys");
// A warning when the latency timer is known and not 1 ms; empty otherwise.
std::string LatencyTimerWarning(const UsbSerialDevice& device);
// Resolves a base spec to a tty: "usb" (the only Kobuki), "usb:<serial>",
// or a path (returned as is). Empty when no matching base is plugged in.
std::string ResolveBaseDevice(const std::string& spec);

}  // namespace org
