// Kobuki discovery and the FTDI latency-timer check against a fake sysfs
// tree (the kernel's layout: bus/usb/devices/<port>/{idVendor,...},
// <port>:1.0/ttyUSBn, bus/usb-serial/devices/ttyUSBn/latency_timer).
// Real USB enumeration through libusb needs hardware and stays untested here.

#include "capture/usb_discovery.h"

#include <fstream>

#include <gtest/gtest.h>

#include "tests/support/test_dir.h"

namespace org {
namespace {

namespace fs = std::filesystem;

void Put(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text << "\n";
}

// One USB device under <root>/bus/usb/devices/<port>, optionally bound to a tty.
void AddDevice(const fs::path& root, const std::string& port, const std::string& vendor, const std::string& product_id,
               const std::string& serial, const std::string& tty, int latency_ms) {
  const fs::path dev = root / "bus/usb/devices" / port;
  Put(dev / "idVendor", vendor);
  Put(dev / "idProduct", product_id);
  Put(dev / "busnum", "1");
  Put(dev / "devnum", "7");
  Put(dev / "serial", serial);
  Put(dev / "product", "FT232R USB UART");
  if (tty.empty()) return;
  fs::create_directories(root / "bus/usb/devices" / (port + ":1.0") / tty);
  Put(root / "bus/usb-serial/devices" / tty / "latency_timer", std::to_string(latency_ms));
}

TEST(KobukiUsbDiscovery, FindsFtdiDevicesAndTheirTtysInSysfs) {
  testing::TestDir dir;
  const fs::path root = dir / "sys";
  AddDevice(root, "1-2", "0403", "6001", "kobuki_A601D8HE", "ttyUSB0", 16);
  AddDevice(root, "1-3.1", "0403", "6001", "FTX1234", "ttyUSB1", 1);  // an FTDI cable, not a base
  AddDevice(root, "1-4", "046d", "0825", "webcam", "", 0);            // not FTDI
  AddDevice(root, "2-1", "0403", "6014", "kobuki_other", "", 0);       // FT232H: another product id
  fs::create_directories(root / "bus/usb/devices/1-2:1.1");             // interfaces are skipped

  const auto all = FindFtdiDevicesInSysfs(root);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].port_path, "1-2");
  EXPECT_EQ(all[0].serial, "kobuki_A601D8HE");
  EXPECT_TRUE(all[0].is_kobuki());
  EXPECT_EQ(all[0].tty, "/dev/ttyUSB0");
  EXPECT_EQ(all[0].latency_timer_ms, 16);
  EXPECT_EQ(all[0].bus, 1);
  EXPECT_EQ(all[0].address, 7);
  EXPECT_EQ(all[1].port_path, "1-3.1");
  EXPECT_FALSE(all[1].is_kobuki());
  EXPECT_EQ(all[1].latency_timer_ms, 1);
}

TEST(KobukiUsbDiscovery, LatencyTimerWarnsUnlessOneMillisecond) {
  testing::TestDir dir;
  const fs::path root = dir / "sys";
  AddDevice(root, "1-2", "0403", "6001", "kobuki_A", "ttyUSB0", 16);
  AddDevice(root, "1-5", "0403", "6001", "kobuki_B", "ttyUSB3", 1);
  EXPECT_EQ(ReadLatencyTimer("/dev/ttyUSB0", root), 16);
  EXPECT_EQ(ReadLatencyTimer("ttyUSB3", root), 1);
  EXPECT_FALSE(ReadLatencyTimer("ttyUSB9", root).has_value());

  const auto bases = FindFtdiDevicesInSysfs(root);
  ASSERT_EQ(bases.size(), 2u);
  const std::string warning = LatencyTimerWarning(bases[0]);
  EXPECT_NE(warning.find("16 ms"), std::string::npos) << warning;
  EXPECT_NE(warning.find("/sys/bus/usb-serial/devices/ttyUSB0/latency_timer"), std::string::npos) << warning;
  EXPECT_EQ(LatencyTimerWarning(bases[1]), "");
  UsbSerialDevice unknown = bases[0];
  unknown.latency_timer_ms = -1;  // unreadable: no warning, no guess
  EXPECT_EQ(LatencyTimerWarning(unknown), "");
}

TEST(KobukiUsbDiscovery, MissingOrGarbledTreeFindsNothing) {
  testing::TestDir dir;
  EXPECT_TRUE(FindFtdiDevicesInSysfs(dir / "nothing").empty());
  const fs::path root = dir / "sys";
  Put(root / "bus/usb/devices/1-1/idVendor", "zz");
  Put(root / "bus/usb/devices/1-1/idProduct", "6001");
  EXPECT_TRUE(FindFtdiDevicesInSysfs(root).empty());
  Put(root / "bus/usb-serial/devices/ttyUSB0/latency_timer", "fast");
  EXPECT_FALSE(ReadLatencyTimer("ttyUSB0", root).has_value());
}

}  // namespace
}  // namespace org
