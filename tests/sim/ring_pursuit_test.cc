// The ring shared by the geometric hunters: slots in bearing order on two
// layers, inside the volume; the progress hysteresis; the hold-off; the
// safety pushes (sonar hits as the fan's range says, collaborators, faces);
// the turn slowdown of the action.
#include "sim/ring_pursuit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace auvhunt::sim {
namespace {

const geometry::Box kVolume{Vec3(0, 0, 0), Vec3(500, 500, 200)};
const Vec3 kEvader(250, 250, 100);

// A hunter at `self` heading east at rest, its sonar seeing nothing.
ObservationView ViewAt(const Vec3& self, std::vector<Vec3> mates = {}) {
  ObservationView v;
  v.self = self;
  v.mates = std::move(mates);
  v.evader = kEvader;
  for (int z = 0; z < geometry::kSonarZones; ++z) {
    v.sonar_bearing[z] = DegToRad(37.5 - 15.0 * z);
    v.sonar_distance[z] = 50.0;
  }
  return v;
}

// A point at `bearing_deg` round the evader, `radius` out and `dz` below it.
Vec3 Around(double bearing_deg, double radius, double dz) {
  const double a = DegToRad(bearing_deg);
  return kEvader + Vec3(radius * std::cos(a), radius * std::sin(a), dz);
}

RingPursuit Make(const RingPursuitConfig& config = {}, const geometry::SonarConfig& sonar = {}) {
  EpisodeConfig episode;
  episode.max_steps = 500;
  return RingPursuit(config, MakeEnvSpec(6, episode, kVolume, sonar));
}

TEST(RingPursuitTest, SlotsFollowTheTeamInBearingOrderOnTwoLayers) {
  // Self at 100°, mates at 10°, 190° and 280°: in bearing order (from −180°)
  // 190°, 280°, 10°, 100°, self last; the two shallower ones above.
  const ObservationView view =
      ViewAt(Around(100, 60, -30), {Around(10, 70, 20), Around(190, 50, -40), Around(280, 80, 30)});
  const RingPursuit ring = Make();
  const RingTeam team = ring.Arrange(view);
  ASSERT_EQ(team.team.size(), 4u);
  EXPECT_EQ(team.ring.order, (std::vector<int>{2, 3, 1, 0}));
  EXPECT_EQ(team.my_rank, 3);
  EXPECT_EQ(team.my_layer, -1.0);  // shallower than two mates: the upper layer
  EXPECT_EQ(team.split, kEvader.z() + 20);
  // Evenly spaced 90° apart from 190°: the ring is turned to −170°.
  EXPECT_NEAR(WrapAngle(team.ring.rotation - DegToRad(-170.0)), 0.0, 1e-9);
  const RingPursuitConfig& c = ring.config();
  for (int rank = 0; rank < 4; ++rank) {
    for (double progress : {0.0, 1.0}) {
      const Vec3 slot = ring.Slot(team, kEvader, rank, -1.0, progress, c.gather_layer_m);
      const Vec3 rel = slot - kEvader;
      const double radius = progress == 0.0 ? c.gather_radius_m : c.capture_radius_m;
      const double layer = progress == 0.0 ? c.gather_layer_m : c.capture_layer_m;
      EXPECT_NEAR(std::hypot(rel.x(), rel.y()), radius, 1e-9);
      EXPECT_NEAR(rel.z(), -layer, 1e-9);
      EXPECT_NEAR(WrapAngle(std::atan2(rel.y(), rel.x()) - DegToRad(-170.0 + 90.0 * rank)), 0.0,
                  1e-9);
    }
  }
  // The deepest hunter sees itself in the lower layer.
  const ObservationView deep =
      ViewAt(Around(280, 80, 30), {Around(10, 70, 20), Around(100, 60, -30), Around(190, 50, -40)});
  EXPECT_EQ(ring.Arrange(deep).my_layer, 1.0);
}

TEST(RingPursuitTest, SlotsStayInsideTheVolumeByTheirMargins) {
  RingPursuitConfig c;
  c.slot_wall_margin_m = 15.0;
  c.slot_depth_margin_m = 6.0;
  const RingPursuit ring = Make(c);
  const ObservationView view = ViewAt(Vec3(5, 5, 3), {Vec3(20, 5, 190)});
  const RingTeam team = ring.Arrange(view);
  for (int rank = 0; rank < 2; ++rank) {
    for (double side : {-1.0, 1.0}) {
      const Vec3 slot = ring.Slot(team, Vec3(2, 2, 2), rank, side, 0.0, c.gather_layer_m);
      EXPECT_GE(slot.x(), 15.0);
      EXPECT_GE(slot.y(), 15.0);
      EXPECT_GE(slot.z(), 6.0);
      EXPECT_LE(slot.z(), 194.0);
    }
  }
}

TEST(RingPursuitTest, MeasuresTheLaggard) {
  const RingPursuit ring = Make();
  const RingPursuitConfig& c = ring.config();
  // Four hunters on their gathering slots at bearings 0°, 90°, 180° and
  // 270°, the first two above; then the last 40 m out beyond its slot.
  const double r = c.gather_radius_m, dz = c.gather_layer_m;
  std::vector<Vec3> mates = {Around(90, r, -dz), Around(180, r, dz), Around(270, r, dz)};
  const ObservationView held = ViewAt(Around(0, r, -dz), mates);
  const OffSlots on = ring.MeasureOffSlots(ring.Arrange(held), kEvader, 0.0);
  EXPECT_NEAR(on.worst, 0.0, 1e-9);
  mates[2] = Around(270, r + 40.0, dz);
  const ObservationView lagging = ViewAt(held.self, mates);
  const RingTeam team = ring.Arrange(lagging);
  const OffSlots off = ring.MeasureOffSlots(team, kEvader, 0.0);
  EXPECT_EQ(team.ring.order[off.laggard], 3);
  EXPECT_NEAR(off.worst, 40.0, 1e-9);
  EXPECT_NEAR(off.second, 0.0, 1e-9);
}

TEST(RingPursuitTest, ProgressClosesOpensAndCommits) {
  const RingPursuit ring = Make();  // close 0.05, open 0.02, commit 0.5, ready 10 m
  struct Case {
    double progress, worst, next;
  } cases[] = {
      {0.0, 5.0, 0.05},   // all hold their slots: close
      {0.98, 5.0, 1.0},   // ... up to closed
      {0.3, 12.0, 0.28},  // one is off: open again
      {0.01, 12.0, 0.0},  // ... down to gathering
      {0.6, 50.0, 0.6},   // committed: no reopening
      {0.6, 9.9, 0.65},   // ... still closing
  };
  for (const Case& k : cases) {
    EXPECT_NEAR(ring.StepProgress(k.progress, k.worst), k.next, 1e-12)
        << k.progress << " " << k.worst;
  }
}

TEST(RingPursuitTest, HoldsOffOutsidePerceptionWhileGathering) {
  const RingPursuit ring = Make();  // perception 50 m + margin 3 m
  const ObservationView view = ViewAt(kEvader + Vec3(100, 0, -28));
  const Vec3 slot = kEvader + Vec3(0, 32, -44);
  EXPECT_NEAR(ring.Holdoff(view, 0.0, slot), std::sqrt(53.0 * 53.0 - 28.0 * 28.0), 1e-9);
  EXPECT_EQ(ring.Holdoff(view, 0.05, slot), 0.0);                      // the ring is closing
  EXPECT_EQ(ring.Holdoff(view, 0.0, view.self + Vec3(5, 0, 0)), 0.0);  // at its slot
  EXPECT_EQ(ring.Holdoff(ViewAt(kEvader + Vec3(100, 0, -60)), 0.0, slot), 0.0);  // beyond reach
}

TEST(RingPursuitTest, SonarHitsPushAwayAndSideways) {
  const double u = VehicleParams{}.u_max;
  ObservationView view = ViewAt(Vec3(250, 250, 100));
  view.sonar_bearing[2] = 0.0;  // dead ahead (east), 5 m
  view.sonar_distance[2] = 5.0;
  const double strength = (15.0 - 5.0) / 15.0;
  const Vec3 pushed = Make().AddPushes(view, Vec3::Zero());
  EXPECT_NEAR(pushed.x(), -2.0 * u * strength, 1e-9);
  EXPECT_NEAR(pushed.y(), -1.5 * u * strength, 1e-9);  // a hit at bearing 0 pushes to starboard
  RingPursuitConfig straight;
  straight.sidestep_gain = 0.0;
  const Vec3 back = Make(straight).AddPushes(view, Vec3::Zero());
  EXPECT_NEAR(back.x(), -2.0 * u * strength, 1e-9);
  EXPECT_EQ(back.y(), 0.0);
}

TEST(RingPursuitTest, TheSonarRangeMeansNothingSeen) {
  // With an avoid range beyond the fan's, a reading at the range is no hit;
  // half a metre short of it is one.
  RingPursuitConfig far;
  far.avoid_range_m = 100.0;
  ObservationView view = ViewAt(Vec3(250, 250, 100));  // every zone reads 50 m
  const RingPursuit ring = Make(far);
  for (int z = 0; z < geometry::kSonarZones; ++z) EXPECT_FALSE(ring.SonarHit(view, z));
  EXPECT_EQ(ring.AddPushes(view, Vec3::Zero()), Vec3::Zero());
  view.sonar_distance[3] = 49.4;
  EXPECT_TRUE(ring.SonarHit(view, 3));
  EXPECT_NE(ring.AddPushes(view, Vec3::Zero()), Vec3::Zero());
  // A longer fan: 50 m is a hit.
  geometry::SonarConfig long_fan;
  long_fan.range_m = 80.0;
  EXPECT_TRUE(Make(far, long_fan).SonarHit(ViewAt(Vec3(250, 250, 100)), 0));
}

TEST(RingPursuitTest, MatesAndFacesPushAway) {
  const double u = VehicleParams{}.u_max;
  const RingPursuit ring = Make();  // mates within 12 m; faces 20 m (x, y), 5 m (z), 6 s ahead
  const ObservationView crowded = ViewAt(Vec3(250, 250, 100), {Vec3(256, 250, 100)});
  const Vec3 apart = ring.AddPushes(crowded, Vec3::Zero());
  EXPECT_NEAR(apart.x(), -1.5 * u * (12.0 - 6.0) / 12.0, 1e-9);
  EXPECT_NEAR(apart.y(), 0.0, 1e-12);
  // Heading west at 2 m/s 25 m from the x face: 13 m from it in 6 s, 7 m
  // inside the margin.
  ObservationView west = ViewAt(Vec3(25, 250, 100));
  west.heading = kPi;
  west.u = 2.0;
  const Vec3 in = ring.AddPushes(west, Vec3::Zero());
  EXPECT_NEAR(in.x(), u * ((20.0 - 13.0) / 20.0 + 0.5), 1e-9);
  // Sinking at 0.5 m/s 6 m above the floor: 3 m from it in 6 s; the depth
  // margin is per policy.
  ObservationView sinking = ViewAt(Vec3(250, 250, 194));
  sinking.w = 0.5;
  EXPECT_NEAR(ring.AddPushes(sinking, Vec3::Zero()).z(), -u * ((197.0 - 195.0) / 5.0 + 0.5), 1e-9);
  RingPursuitConfig narrow;
  narrow.face_depth_margin_m = 3.0;
  EXPECT_EQ(Make(narrow).AddPushes(sinking, Vec3::Zero()).z(), 0.0);
}

TEST(RingPursuitTest, ActionsSlowDownToTurn) {
  const VehicleParams vehicle;
  const double step = 0.5 * kKnot;
  ObservationView view = ViewAt(Vec3(250, 250, 100));
  view.u = vehicle.u_max;
  auto surge = [&](const RingPursuit& ring, double bearing_deg) {
    const double a = DegToRad(bearing_deg);
    float action[3];
    ring.ToAction(view, vehicle.u_max * Vec3(std::cos(a), std::sin(a), 0.0), action);
    EXPECT_NEAR(action[2], std::clamp(bearing_deg / 15.0, -1.0, 1.0), 1e-6);
    return view.u + action[0] * step;  // the surge asked for
  };
  RingPursuitConfig eased;
  eased.reverse_speed_factor = 0.3;
  eased.ease_turns = true;
  const RingPursuit plain = Make(), smooth = Make(eased);
  EXPECT_NEAR(surge(plain, 0.0), vehicle.u_max, 1e-6);
  EXPECT_NEAR(surge(plain, 60.0), vehicle.u_max, 1e-6);  // no easing
  EXPECT_NEAR(surge(smooth, 60.0), vehicle.u_max * (0.5 + 0.5 * std::cos(kPi / 6)), 1e-6);
  // Behind: 0.5 and 0.3 of top speed (one step of 0.5 kn at most).
  EXPECT_NEAR(surge(plain, 150.0), vehicle.u_max - step, 1e-6);
  view.u = 0.5 * vehicle.u_max;
  EXPECT_NEAR(surge(plain, 150.0), 0.5 * vehicle.u_max, 1e-6);
  view.u = 0.3 * vehicle.u_max;
  EXPECT_NEAR(surge(smooth, -150.0), 0.3 * vehicle.u_max, 1e-6);
}

}  // namespace
}  // namespace auvhunt::sim
