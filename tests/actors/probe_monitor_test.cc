#include "actors/probe_monitor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace budvln::actors {
namespace {

// A straight reference path along -Z: start (0,0,0), waypoints every 2 m, goal
// at (0,0,-10). An agent with yaw 0 walks along it.
std::vector<Vec3d> StraightPath() {
  return {{0, 0, 0}, {0, 0, -2}, {0, 0, -4}, {0, 0, -6}, {0, 0, -8}, {0, 0, -10}};
}

struct Walker {
  TriggerConfig cfg;
  ProbeMonitor monitor;
  Vec3f pos{0, 0, 0};
  float yaw = 0;
  int step = 0;
  explicit Walker(TriggerConfig c = {}) : cfg(c), monitor(c, StraightPath()) {
    monitor.Start(pos, yaw, Goal());
  }
  double Goal() const { return std::hypot(pos[0], pos[2] + 10.0); }
  std::optional<EndReason> Act(Action a) {
    if (a == Action::kForward) {
      pos[0] -= 0.25f * std::sin(yaw);
      pos[2] -= 0.25f * std::cos(yaw);
    } else if (a == Action::kTurnLeft) {
      yaw += static_cast<float>(M_PI / 12);
    } else if (a == Action::kTurnRight) {
      yaw -= static_cast<float>(M_PI / 12);
    }
    return monitor.Observe(step++, a, pos, yaw, Goal());
  }
  std::optional<EndReason> Repeat(Action a, int n) {
    std::optional<EndReason> r;
    for (int i = 0; i < n && !r; ++i) r = Act(a);
    return r;
  }
};

TEST(ProbeMonitorTest, AGoodProbeFiresNothing) {
  Walker w;
  EXPECT_FALSE(w.Repeat(Action::kForward, 32));  // 8 m: 2 m from the goal
  EXPECT_EQ(w.monitor.furthest_waypoint(), 4);
  EXPECT_EQ(w.Act(Action::kStop), std::nullopt);
}

TEST(ProbeMonitorTest, PrematureStopFiresOnlyItself) {
  Walker w;
  EXPECT_FALSE(w.Repeat(Action::kForward, 8));
  EXPECT_EQ(w.Act(Action::kStop), EndReason::kPrematureStop);
}

TEST(ProbeMonitorTest, StopAtExactlyTheRadiusIsPremature) {
  Walker w;
  EXPECT_FALSE(w.Repeat(Action::kForward, 28));  // 7 m walked: exactly 3.0 m left
  EXPECT_DOUBLE_EQ(w.Goal(), 3.0);
  EXPECT_EQ(w.Act(Action::kStop), EndReason::kPrematureStop);
}

TEST(ProbeMonitorTest, OffTrackByDistance) {
  TriggerConfig c;
  c.max_heading_error_deg = 180;  // isolate the distance test
  Walker w(c);
  EXPECT_FALSE(w.Repeat(Action::kTurnLeft, 6));  // face -X
  // 3 m to the side: offending from the 13th step on; fires after patience.
  auto r = w.Repeat(Action::kForward, 40);
  EXPECT_EQ(r, EndReason::kOffTrack);
  EXPECT_NEAR(w.pos[0], -(3.0 + 0.25 * (c.off_track_patience + 1)), 1e-4);
}

TEST(ProbeMonitorTest, OffTrackByHeadingNeedsPatience) {
  Walker w;
  // Turning around takes 12 steps; the heading error exceeds 120 degrees from
  // the 9th: 4 offending steps, within the patience of 10.
  EXPECT_FALSE(w.Repeat(Action::kTurnLeft, 12));
  // Walking away from the path keeps offending: the 11th offending step (the
  // 7th forward) fires.
  EXPECT_FALSE(w.Repeat(Action::kForward, 6));
  EXPECT_EQ(w.Act(Action::kForward), EndReason::kOffTrack);
}

TEST(ProbeMonitorTest, StallFiresAfterSixtyStepsWithoutProgress) {
  TriggerConfig c;
  c.max_heading_error_deg = 180;
  Walker w(c);
  EXPECT_FALSE(w.Repeat(Action::kForward, 8));  // reaches z = -2
  const int progress_at = w.monitor.first_reached_at(1);
  EXPECT_EQ(progress_at, 4);  // 1.0 m from (0,0,-2) after 4 steps
  // Spin in place: no new waypoint. The stall fires 60 actions after progress.
  int actions = 8;
  std::optional<EndReason> r;
  while (!r) {
    r = w.Act(Action::kTurnLeft);
    ++actions;
  }
  EXPECT_EQ(r, EndReason::kStall);
  // Waypoint 1 was first reached after 4 actions: the stall fires at 4 + 60.
  EXPECT_EQ(actions, 64);
}

TEST(ProbeMonitorTest, ForcedStopInsideTheGoalZone) {
  TriggerConfig c;
  c.forced_stop_grace_steps = 5;
  Walker w(c);
  EXPECT_FALSE(w.Repeat(Action::kForward, 29));  // 2.75 m left: first step in the zone
  EXPECT_FALSE(w.Repeat(Action::kForward, 3));
  EXPECT_EQ(w.Act(Action::kForward), EndReason::kForcedStop);
}

TEST(ProbeMonitorTest, RecordsWhenEachWaypointWasFirstReached) {
  Walker w;
  w.Repeat(Action::kForward, 18);  // 4.5 m
  EXPECT_EQ(w.monitor.furthest_waypoint(), 2);
  EXPECT_EQ(w.monitor.first_reached_at(0), 0);
  EXPECT_EQ(w.monitor.first_reached_at(1), 4);   // within 1 m of z=-2 at z=-1
  EXPECT_EQ(w.monitor.first_reached_at(2), 12);  // within 1 m of z=-4 at z=-3
  EXPECT_EQ(w.monitor.first_reached_at(3), -1);
}

TEST(ProbeMonitorTest, GeometryHelpers) {
  ProbeMonitor m(TriggerConfig{}, StraightPath());
  EXPECT_NEAR(m.DistanceToPath({1.5f, 0, -3}), 1.5, 1e-6);
  EXPECT_NEAR(m.DistanceToPath({0, 0, 2}), 2.0, 1e-6);  // beyond the start
  EXPECT_NEAR(m.HeadingError({0, 0, 0}, 0.f), 0.0, 1e-6);
  EXPECT_NEAR(m.HeadingError({0, 0, 0}, static_cast<float>(M_PI / 2)), M_PI / 2, 1e-6);
  EXPECT_NEAR(m.HeadingError({0, 0, 0}, static_cast<float>(M_PI)), M_PI, 1e-6);
}

}  // namespace
}  // namespace budvln::actors
