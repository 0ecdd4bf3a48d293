// Agent motion on the navmesh (docs/reference.md "The task"): a pose is a navmesh
// point plus a yaw; MOVE_FORWARD slides along walls (Detour
// moveAlongSurface) and is a collision when the agent moved less than
// commanded; turns change the yaw only.
//
// Conventions: yaw 0 faces -Z; a positive yaw turns left (counter-clockwise
// seen from above); yaw is kept in (-pi, pi]. Quaternions are [x, y, z, w].
//
// Thread safety: pure functions of their arguments, except that they use the
// caller's NavQuery (one per thread).
#pragma once

#include <array>

#include "core/records.h"
#include "env/env_config.h"
#include "env/nav_query.h"

namespace budvln::env {

inline constexpr double kPi = 3.14159265358979323846;

// The unit forward direction (horizontal) of a yaw.
Vec3f Heading(float yaw);
// The yaw that faces from `from` toward `to` (horizontal components only).
float YawTowards(const Vec3f& from, const Vec3f& to);
// An angle wrapped to (-pi, pi].
float WrapAngle(double angle);
// Yaw of a quaternion [x, y, z, w] (the heading of its rotated -Z axis), and
// the yaw-only quaternion of a yaw.
float YawFromQuaternion(const std::array<double, 4>& q);
std::array<double, 4> QuaternionFromYaw(double yaw);

struct AgentPose {
  NavPoint point;
  float yaw = 0.f;
  bool operator==(const AgentPose& o) const { return point == o.point && yaw == o.yaw; }
};

struct MotionResult {
  AgentPose pose;
  bool collided = false;  // a forward move that was clamped (never true for turns or STOP)
};

// Applies one action (STOP leaves the pose unchanged).
MotionResult ApplyAction(NavQuery* query, const AgentPose& pose, Action action,
                         const EnvConfig& config);

}  // namespace budvln::env
