#pragma once

// A camera read straight through Video4Linux2 (videodev2.h), with
// memory-mapped buffers. Unlike a generic capture API it keeps what the
// driver knows about each frame: the driver's time stamp (CLOCK_MONOTONIC
// when the driver says so, V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC; start of
// exposure or end of frame as flagged) and its sequence number, so dropped
// frames are counted. Exposure is switched to manual and locked (a moving
// auto-exposure changes floor reflections between frames); every control
// read back is recorded for the manifest.
//
// Pixel formats: YUYV (converted with cvtColor) or MJPEG (decoded).

#include <cstdint>
#include <string>
#include <vector>

#include "capture/camera_source.h"

namespace org {

class V4l2Camera : public CameraSource {
 public:
  // Opens and configures the device; throws org::Error naming the device
  // and the ioctl that failed.
  V4l2Camera(const std::string& device, const CameraOptions& options);
  ~V4l2Camera() override;
  void Start() override;
  void Stop() override;
  bool Grab(CameraFrame* frame, double timeout_s) override;
  CameraInfo info() const override { return info_; }

 private:
  void Configure();
  void MapBuffers();
  void LockExposure();

  std::string device_;
  CameraOptions options_;
  int fd_ = -1;
  uint32_t pixel_format_ = 0;
  struct Buffer {
    void* start = nullptr;
    size_t length = 0;
  };
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  bool monotonic_stamps_ = false;
  CameraInfo info_;
};

// The decisions V4l2Camera makes from what the driver answers, as plain
// functions (tested without a device).
//
// Format: the driver answers VIDIOC_S_FMT with what it can do; `offers` are
// those answers for the formats tried in order of preference (YUYV, MJPEG).
// The first offer at the requested size wins; if none has it, the last
// accepted one (the driver's nearest size) - the caller warns.
struct V4l2FormatOffer {
  uint32_t pixel_format = 0;  // what the driver set (0: S_FMT failed)
  uint32_t requested_format = 0;
  int width = 0, height = 0;
};
// Index into `offers`, or -1 when the driver accepted none of the formats.
int PickV4l2Format(const std::vector<V4l2FormatOffer>& offers, int width, int height);
// Frame time: the driver's stamp when it is CLOCK_MONOTONIC (buffer flags),
// else the arrival time (`arrival_s`, host monotonic). `time_source`
// receives how it was obtained ("driver monotonic, start of exposure", ...).
double V4l2FrameTime(long stamp_sec, long stamp_usec, uint32_t buffer_flags, double arrival_s,
                     std::string* time_source = nullptr);
// Frames per second from VIDIOC_G/S_PARM's timeperframe (s per frame as a
// fraction); `fallback` when the driver gives 0.
double FpsFromTimePerFrame(uint32_t numerator, uint32_t denominator, double fallback);

// A video capture node found on this machine.
struct V4l2DeviceInfo {
  std::string path;      // /dev/videoN
  std::string card;      // e.g. "HD Pro Webcam C920"
  std::string driver;    // e.g. "uvcvideo"
  std::string bus_info;  // e.g. "usb-0000:00:14.0-1"
  bool capture = false;  // can capture video (not a metadata node)
};
// Lists /dev/video* nodes and their capabilities (empty when none).
std::vector<V4l2DeviceInfo> ListV4l2Devices();

}  // namespace org
