// EmbreeScene: one committed Embree scene (a triangle mesh and its BVH) per
// RenderScene, on the process-wide Embree device. Private to env/render: the
// only header that includes Embree's, so users of env never see Embree types.
//
// Thread safety: immutable after construction. Embree allows any number of
// threads to trace one committed scene at once (docs/reference.md "Rendering"); the
// scene is never modified or re-committed after the constructor.
#pragma once

#include <embree3/rtcore.h>

#include "env/scene.h"

namespace budvln::env {

class EmbreeScene {
 public:
  // Uploads the scene's vertices and triangles (geometry id 0, primitive id =
  // triangle index) and commits. Throws Error on an Embree failure.
  explicit EmbreeScene(const Scene& scene);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  RTCScene handle() const { return scene_; }

 private:
  void Build(const Scene& scene);

  RTCDevice device_ = nullptr;  // a reference to the shared device
  RTCScene scene_ = nullptr;
};

// Throws Error("embree: <what>: <device error>") when the device reports an
// error since the last check.
void CheckEmbree(RTCDevice device, const char* what);

}  // namespace budvln::env
