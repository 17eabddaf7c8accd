// The observation codec is the one place that knows the layout of
// docs/model.md#observation: what it encodes it decodes, its collaborator
// rewrite is the episode's own encoding, and the episode's observation is its
// output.
#include "sim/observation_codec.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/angles.h"
#include "geometry/scenarios.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"

namespace auvhunt::sim {
namespace {

EnvSpec TrainingSpec(bool relative_bearing) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.episode.relative_bearing = relative_bearing;
  return (*LocalBatchedEnv::Create(world, config))->spec();
}

TEST(ObservationCodecTest, DecodeInvertsEncode) {
  for (bool relative : {false, true}) {
    const EnvSpec spec = TrainingSpec(relative);
    const ObservationCodec codec(spec);
    VehicleState self;
    self.position = Vec3(310, 120, 80);
    self.heading = 0.7;
    self.u = 1.5;
    self.w = -0.2;
    self.r = 0.05;
    std::vector<Vec3> mates;
    for (int k = 1; k < spec.num_hunters; ++k) mates.push_back(Vec3(300 + 9 * k, 150 - 7 * k, 90));
    geometry::SonarReading sonar;
    for (int z = 0; z < geometry::kSonarZones; ++z)
      sonar.zones[z] = {0.1 * z - 0.3, 10.0 + z, true};
    std::vector<float> obs(spec.observation_size());
    codec.Encode(self, mates.data(), Vec3(350, 160, 70), sonar, obs.data());
    const ObservationView v = codec.Decode(obs.data());
    EXPECT_NEAR(v.self.x(), 310, 1e-3);
    EXPECT_NEAR(v.self.z(), 80, 1e-3);
    EXPECT_NEAR(v.heading, 0.7, 1e-5);
    EXPECT_NEAR(v.u, 1.5, 1e-5);
    EXPECT_NEAR(v.r, 0.05, 1e-5);
    ASSERT_EQ(v.mates.size(), mates.size());
    for (size_t k = 0; k < mates.size(); ++k) EXPECT_LT((v.mates[k] - mates[k]).norm(), 1e-2);
    EXPECT_LT((v.evader - Vec3(350, 160, 70)).norm(), 1e-2);
    EXPECT_NEAR(v.sonar_distance[3], 13.0, 1e-4);
    EXPECT_NEAR(v.sonar_bearing[0], -0.3, 1e-5);
  }
}

TEST(ObservationCodecTest, WriteMatesChangesOnlyCollaboratorsAndCentroid) {
  const EnvSpec spec = TrainingSpec(true);
  const ObservationCodec codec(spec);
  VehicleState self;
  self.position = Vec3(100, 100, 100);
  std::vector<Vec3> mates(spec.num_hunters - 1, Vec3(120, 90, 95));
  std::vector<float> obs(spec.observation_size(), 0.5f);
  const std::vector<float> before = obs;
  codec.WriteMates(self, mates.data(), obs.data());
  for (int k = 0; k < spec.observation_size(); ++k) {
    const std::string& name = spec.observation[k].name;
    const bool rewritten = name.rfind("mate", 0) == 0 || name.rfind("centroid", 0) == 0;
    if (rewritten) {
      EXPECT_NE(obs[k], before[k]) << name;
    } else {
      EXPECT_EQ(obs[k], before[k]) << name;
    }
  }
}

// Rewriting an episode's own observation with the positions it last heard
// of, read back from the global state's history, gives it back bit for bit
// (L = 0: the collaborators are where they are now).
TEST(ObservationCodecTest, RewritingWithTheHeardPositionsIsTheIdentity) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.num_envs = 2;
  config.episode.delay.latency = 0;
  config.episode.jitter = true;
  auto env = *LocalBatchedEnv::Create(world, config);
  const EnvSpec& spec = env->spec();
  const ObservationCodec codec(spec);
  RandomPolicy policy(spec, 3);
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> actions;
  const int h = spec.num_hunters, d = spec.observation_size(), g = spec.global_state_size();
  for (int t = 0; t < 20; ++t) {
    policy.Act(step, &actions);
    ASSERT_TRUE(env->Step(actions, &step).ok());
    for (int k = 0; k < config.num_envs; ++k) {
      const float* global = step.global_state.data() + k * g;
      std::vector<float> obs(step.observation.begin() + k * h * d,
                             step.observation.begin() + (k + 1) * h * d);
      const std::vector<float> original = obs;
      for (int i = 0; i < h; ++i) {
        std::vector<Vec3> mates;
        for (int s = 1; s < h; ++s)
          mates.push_back(codec.HunterFromGlobal(global, (i + s) % h).position);
        VehicleState self = codec.HunterFromGlobal(global, i);
        codec.WriteMates(self, mates.data(), obs.data() + i * d);
      }
      // The global state holds float32 positions, the episode doubles: the
      // rewrite agrees to float precision.
      for (int n = 0; n < h * d; ++n) EXPECT_NEAR(obs[n], original[n], 2e-5) << n;
    }
  }
}

}  // namespace
}  // namespace auvhunt::sim

namespace auvhunt::sim {
namespace {

// The central critic's state: hunter `first`'s block comes first, then the
// others in cyclic order; positions as the observation's, ψ as cos / sin.
TEST(ObservationCodecTest, CentralStateStartsAtTheHunterItIsFor) {
  const EnvSpec spec = TrainingSpec(false);
  const ObservationCodec codec(spec);
  const int h = spec.num_hunters;
  std::vector<VehicleState> hunters(h);
  for (int i = 0; i < h; ++i) {
    hunters[i].position = Vec3(100 + 10 * i, 200, 50 + i);
    hunters[i].heading = 0.3 * i;
    hunters[i].u = 0.2 * i;
  }
  std::vector<float> global(spec.global_state_size());
  codec.EncodeGlobalState(hunters, Vec3(250, 250, 100), Vec3(2, 0, 0), 0.5, global.data());
  const int c = codec.central_state_size();
  ASSERT_EQ(c, 8 * h + 7);
  std::vector<float> from0(c), from2(c);
  codec.CentralState(global.data(), 0, from0.data());
  codec.CentralState(global.data(), 2, from2.data());
  for (int k = 0; k < h; ++k) {
    for (int n = 0; n < 8; ++n) EXPECT_EQ(from2[8 * k + n], from0[8 * ((k + 2) % h) + n]) << k;
  }
  // Hunter 2's own block: x as the observation scales it, cos ψ, sin ψ.
  std::vector<float> obs(spec.observation_size());
  geometry::SonarReading sonar;
  std::vector<Vec3> mates(h - 1, Vec3(0, 0, 0));
  codec.Encode(hunters[2], mates.data(), Vec3(250, 250, 100), sonar, obs.data());
  EXPECT_FLOAT_EQ(from2[0], obs[0]);
  EXPECT_FLOAT_EQ(from2[3], std::cos(0.6f));
  EXPECT_FLOAT_EQ(from2[4], std::sin(0.6f));
  // The evader and the clock close every hunter's state alike.
  for (int n = 8 * h; n < c; ++n) EXPECT_EQ(from0[n], from2[n]);
  EXPECT_FLOAT_EQ(from0[c - 1], 0.5f);
}

}  // namespace
}  // namespace auvhunt::sim

namespace auvhunt::sim {
namespace {

// Variant evader_velocity: two more numbers, 0 on the first step, then the
// evader's horizontal velocity over its speed, in each hunter's own frame
// (so rotated back by ψ it is the same world vector for every hunter).
TEST(ObservationCodecTest, EvaderVelocityVariantIsInTheHuntersFrame) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.episode.evader_velocity = true;
  auto env = *LocalBatchedEnv::Create(world, config);
  const EnvSpec& spec = env->spec();
  const int d = spec.observation_size();
  ASSERT_EQ(d, 42);
  EXPECT_EQ(spec.observation[d - 2].name, "evader.v_forward");
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  for (int i = 0; i < spec.num_hunters; ++i) {
    EXPECT_EQ(step.observation[i * d + d - 2], 0.0f);
    EXPECT_EQ(step.observation[i * d + d - 1], 0.0f);
  }
  std::vector<float> actions(spec.num_hunters * 3, 0.0f);
  ASSERT_TRUE(env->Step(actions, &step).ok());
  const ObservationCodec codec(spec);
  Vec3 first = Vec3::Zero();
  for (int i = 0; i < spec.num_hunters; ++i) {
    const float* o = &step.observation[i * d];
    const double psi = codec.Decode(o).heading;
    const double f = o[d - 2], l = o[d - 1];
    const Vec3 world_v(std::cos(psi) * f - std::sin(psi) * l, std::sin(psi) * f + std::cos(psi) * l,
                       0);
    EXPECT_NEAR(world_v.norm(), 1.0, 0.05) << "the evader runs at its speed in still water";
    if (i == 0) first = world_v;
    EXPECT_NEAR((world_v - first).norm(), 0.0, 1e-4) << i;
  }
}

// Variant ring_gaps: three more numbers, last, the angles around the evader
// from the hunter to its nearest collaborator counter-clockwise and clockwise
// and the ring's largest gap, each angle/π − 1; the predictor slot's rewrite
// of the collaborators rewrites them too.
TEST(ObservationCodecTest, RingGapsVariantIsWhereTheHunterStandsInTheRing) {
  for (bool relative : {false, true}) {
    auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
    BatchConfig config;
    config.episode.relative_bearing = relative;
    config.episode.ring_gaps = true;
    const EnvSpec spec = (*LocalBatchedEnv::Create(world, config))->spec();
    const int d = spec.observation_size();
    ASSERT_EQ(d, 43);
    EXPECT_EQ(spec.observation[d - 3].name, "ring.gap_ahead");
    EXPECT_EQ(spec.observation[d - 1].name, "ring.largest_gap");
    const ObservationCodec codec(spec);
    const Vec3 evader(250, 240, 90);
    auto at = [&](double deg) {
      const double a = DegToRad(deg);
      return Vec3(evader.x() + 30 * std::cos(a), evader.y() + 30 * std::sin(a), 95);
    };
    VehicleState self;
    self.position = at(0);
    self.heading = 1.1;
    std::vector<Vec3> mates = {at(90), at(180), at(200), at(300), at(330)};
    geometry::SonarReading sonar;
    std::vector<float> obs(d);
    codec.Encode(self, mates.data(), evader, sonar, obs.data());
    EXPECT_NEAR(obs[d - 3], 90.0 / 180 - 1, 1e-4) << "ahead: the mate at 90°";
    EXPECT_NEAR(obs[d - 2], 30.0 / 180 - 1, 1e-4) << "behind: the mate at 330°";
    EXPECT_NEAR(obs[d - 1], 100.0 / 180 - 1, 1e-4) << "largest: 200° to 300°";
    // A predictor believes the mate at 90° is at 150°: 150° ahead, and the
    // largest gap is now 0° to 150°.
    mates[0] = at(150);
    codec.WriteMates(self, mates.data(), obs.data());
    EXPECT_NEAR(obs[d - 3], 150.0 / 180 - 1, 1e-4);
    EXPECT_NEAR(obs[d - 2], 30.0 / 180 - 1, 1e-4);
    EXPECT_NEAR(obs[d - 1], 150.0 / 180 - 1, 1e-4);
  }
}

}  // namespace
}  // namespace auvhunt::sim
