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

// actors.triggers.heading_guard_m: facing away while on the path offends
// only beyond the guard. Turned around at the start, the heading test alone
// fires (the paper's rule); with a 1.1 m guard it waits until the agent,
// still facing away, has walked more than 1.1 m from the path.
TEST(ProbeMonitorTest, TheHeadingGuardSparesAnAgentOnThePath) {
  TriggerConfig paper;
  paper.off_track_patience = 0;  // fire on the first offending step
  Walker v(paper);
  EXPECT_EQ(v.Repeat(Action::kTurnLeft, 12), EndReason::kOffTrack);

  TriggerConfig c = paper;
  c.heading_guard_m = 1.1;
  Walker w(c);
  EXPECT_FALSE(w.Repeat(Action::kTurnLeft, 12));  // facing +Z, 180 degrees off, on the path
  w.yaw = static_cast<float>(M_PI);
  // Walking +Z from the start: 1.0 m from the path after 4 steps, 1.25 after 5.
  EXPECT_FALSE(w.Repeat(Action::kForward, 4));
  EXPECT_EQ(w.Act(Action::kForward), EndReason::kOffTrack);
  EXPECT_NEAR(w.pos[2], 1.25, 1e-5);
}

// actors.triggers.off_track_in_goal_zone: false leaves the goal zone to the
// stop triggers. An agent that walks past the goal faces away from it (the
// next point is the goal): with the paper's rule the heading fires there,
// with the exception the forced stop does once the agent lingers.
TEST(ProbeMonitorTest, TheGoalZoneCanBeLeftToTheStopTriggers) {
  for (bool in_zone : {true, false}) {
    TriggerConfig c;
    c.off_track_patience = 2;
    c.forced_stop_grace_steps = 30;
    c.waypoint_reached_m = 0.1;  // a point counts only when stood on
    c.off_track_in_goal_zone = in_zone;
    Walker w(c);
    // Past the goal (z = -10 at step 40) to z = -10.75, then turning in place.
    std::optional<EndReason> r = w.Repeat(Action::kForward, 43);
    if (!r) r = w.Repeat(Action::kTurnLeft, 100);
    EXPECT_EQ(r, in_zone ? EndReason::kOffTrack : EndReason::kForcedStop) << in_zone;
    EXPECT_EQ(w.step, in_zone ? 43 : 58) << in_zone;  // the zone starts at step 29
    EXPECT_LT(w.Goal(), c.success_distance_m);
  }
}

// actors.triggers.progress: nearest counts a point as soon as the agent is
// nearer to it than to any other reference point, where reached needs 1 m.
TEST(ProbeMonitorTest, ProgressByTheNearestReferencePoint) {
  TriggerConfig c;
  c.progress = "nearest";
  Walker w(c);
  EXPECT_FALSE(w.Repeat(Action::kForward, 4));  // z = -1.0: equidistant, the first wins
  EXPECT_EQ(w.monitor.furthest_waypoint(), 0);
  EXPECT_FALSE(w.Act(Action::kForward));  // z = -1.25: nearer to (0,0,-2)
  EXPECT_EQ(w.monitor.furthest_waypoint(), 1);
  EXPECT_EQ(w.monitor.first_reached_at(1), 5);
  // 3 m to the side of z = -6 counts too (reached would need 1 m).
  w.pos = {3.f, 0.f, -6.f};
  EXPECT_FALSE(w.Act(Action::kTurnLeft));
  EXPECT_EQ(w.monitor.furthest_waypoint(), 3);
  EXPECT_EQ(w.monitor.first_reached_at(3), 6);
  EXPECT_EQ(w.monitor.first_reached_at(2), -1);  // skipped
  // Going back never lowers it.
  w.pos = {0.f, 0.f, -2.f};
  EXPECT_FALSE(w.Act(Action::kTurnRight));
  EXPECT_EQ(w.monitor.furthest_waypoint(), 3);

  Walker reached;  // the default, for contrast
  reached.pos = {3.f, 0.f, -6.f};
  EXPECT_FALSE(reached.Act(Action::kTurnLeft));
  EXPECT_EQ(reached.monitor.furthest_waypoint(), 0);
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
