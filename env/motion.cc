#include "env/motion.h"

#include <cmath>

namespace budvln::env {

Vec3f Heading(float yaw) { return {-std::sin(yaw), 0.f, -std::cos(yaw)}; }

float YawTowards(const Vec3f& from, const Vec3f& to) {
  return static_cast<float>(std::atan2(-(to[0] - from[0]), -(to[2] - from[2])));
}

float WrapAngle(double angle) {
  double a = std::remainder(angle, 2 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2 * kPi;
  return static_cast<float>(a);
}

float YawFromQuaternion(const std::array<double, 4>& q) {
  // Rotate (0, 0, -1) by q = (x, y, z, w): the third column of the rotation
  // matrix, negated.
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double fx = -(2 * (x * z + w * y));
  const double fz = -(1 - 2 * (x * x + y * y));
  return static_cast<float>(std::atan2(-fx, -fz));
}

std::array<double, 4> QuaternionFromYaw(double yaw) {
  return {0.0, std::sin(yaw / 2), 0.0, std::cos(yaw / 2)};
}

MotionResult ApplyAction(NavQuery* query, const AgentPose& pose, Action action,
                         const EnvConfig& config) {
  MotionResult r;
  r.pose = pose;
  const double turn = config.turn_deg * kPi / 180.0;
  switch (action) {
    case Action::kStop:
      break;
    case Action::kTurnLeft:
      r.pose.yaw = WrapAngle(pose.yaw + turn);
      break;
    case Action::kTurnRight:
      r.pose.yaw = WrapAngle(pose.yaw - turn);
      break;
    case Action::kForward: {
      const Vec3f h = Heading(pose.yaw);
      const auto step = static_cast<float>(config.forward_step_m);
      const Vec3f& p = pose.point.position;
      const Vec3f target{p[0] + step * h[0], p[1], p[2] + step * h[2]};
      const NavQuery::Move m = query->MoveAlongSurface(pose.point, target);
      r.pose.point = m.end;
      r.collided = m.collided;
      break;
    }
  }
  return r;
}

}  // namespace budvln::env
