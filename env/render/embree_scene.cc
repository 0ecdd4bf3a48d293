#include "env/render/embree_scene.h"

#include <cstring>

#include "core/error.h"

namespace budvln::env {

namespace {

const char* ErrorName(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error";
}

// The process-wide device, created on first use and kept for the process's
// lifetime (RenderScenes hold references to it).
RTCDevice SharedDevice() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (d == nullptr)
      Fail("embree: cannot create a device: {}", ErrorName(rtcGetDeviceError(nullptr)));
    return d;
  }();
  return device;
}

}  // namespace

void CheckEmbree(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) Fail("embree: {}: {}", what, ErrorName(e));
}

static_assert(sizeof(Vec3f) == 3 * sizeof(float), "vertices are uploaded as packed float3");

EmbreeScene::EmbreeScene(const Scene& scene) {
  device_ = SharedDevice();
  rtcRetainDevice(device_);
  try {
    Build(scene);
  } catch (...) {
    if (scene_ != nullptr) rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw;
  }
}

void EmbreeScene::Build(const Scene& scene) {
  scene_ = rtcNewScene(device_);
  CheckEmbree(device_, "rtcNewScene");
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  if (!scene.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    // Embree allocates these with the padding its SIMD loads need.
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, sizeof(Vec3f), scene.vertices.size()));
    auto* indices = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), scene.triangles.size()));
    CheckEmbree(device_, "rtcSetNewGeometryBuffer");
    std::memcpy(vertices, scene.vertices.data(), scene.vertices.size() * sizeof(Vec3f));
    std::memcpy(indices, scene.triangles.data(), scene.triangles.size() * 3 * sizeof(uint32_t));
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene_, geom, 0);
    rtcReleaseGeometry(geom);
    CheckEmbree(device_, "building the triangle geometry");
  }
  rtcCommitScene(scene_);
  CheckEmbree(device_, "rtcCommitScene");
}

EmbreeScene::~EmbreeScene() {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

}  // namespace budvln::env
