// Episode videos: the poses an agent passes following a path, text overlays
// and a video file writer (OpenCV VideoWriter behind a small seam).
//
// Codecs (Debian's libopencv-videoio with FFmpeg): ".mp4" is written as
// MPEG-4 part 2 ('mp4v'), ".avi" as Motion JPEG ('MJPG'); both open in
// common players.
//
// Thread safety: PosesAlongPath and OverlayText are pure; a VideoFile is used
// by one thread at a time.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/records.h"

namespace budvln::env {

// The poses of an agent that starts at path[0] facing `start_yaw` (radians)
// and follows the polyline: at each waypoint it turns toward the next one in
// steps of at most turn_deg (one pose per step), then walks there in steps of
// at most step_m (one pose per step), ending on the last point. The first
// pose is the start. Throws Error if step_m or turn_deg is not positive.
std::vector<Pose> PosesAlongPath(const std::vector<Vec3d>& path, double start_yaw, double step_m,
                                 double turn_deg);

// Yaw (radians, positive = left of -Z) of a yaw-only quaternion [x, y, z, w].
double YawOfQuaternion(const std::array<double, 4>& xyzw);

// Draws `text` in white on a dark band across the top of an RGB image,
// wrapped to its width (as many lines as needed, up to a third of the height).
void OverlayText(std::span<uint8_t> rgb, int width, int height, const std::string& text);

class VideoFile {
 public:
  // Opens `path` (.mp4 or .avi) for width x height RGB frames. Throws Error
  // naming the path for another extension or when it cannot be opened.
  VideoFile(const std::string& path, int width, int height, double fps);
  ~VideoFile();
  VideoFile(const VideoFile&) = delete;
  VideoFile& operator=(const VideoFile&) = delete;

  // Appends one frame (width * height * 3 bytes, HWC RGB).
  void Write(std::span<const uint8_t> rgb);
  // Finishes the file (also done by the destructor). Throws Error on failure.
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  int width_, height_;
};

}  // namespace budvln::env
