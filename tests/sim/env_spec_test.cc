// The environment describes itself: its spec carries the resolved episode
// configuration, travels as one JSON value, and names the first field two
// specs differ in.
#include <gtest/gtest.h>

#include "geometry/scenarios.h"
#include "sim/env_spec_json.h"
#include "sim/local_batched_env.h"

namespace auvhunt::sim {
namespace {

EnvSpec SpecOf(const std::string& scenario, const EpisodeConfig& episode) {
  auto world = *geometry::World::Build(*geometry::LoadScenario(scenario));
  BatchConfig config;
  config.episode = episode;
  return (*LocalBatchedEnv::Create(world, config))->spec();
}

TEST(EnvSpecTest, CarriesTheResolvedEpisodeConfiguration) {
  EpisodeConfig episode;
  episode.delay.latency = 4;
  episode.delay.loss_probability = 0.25;
  episode.reward = RewardPreset::kProgress;
  episode.relative_bearing = true;
  const EnvSpec spec = SpecOf("learn-chase", episode);
  EXPECT_EQ(spec.num_hunters, 2);
  EXPECT_EQ(spec.max_steps, 150);  // the layout's, resolved
  EXPECT_EQ(spec.episode.max_steps, 150);
  EXPECT_EQ(spec.episode.delay.latency, 4);
  EXPECT_EQ(spec.episode.reward, RewardPreset::kProgress);
  EXPECT_TRUE(spec.episode.relative_bearing);
  EXPECT_GT(spec.episode.vehicle.max_thrust_u, 0.0);  // the default limit, resolved
  EXPECT_EQ(spec.volume.max.x(), 200.0);
  EXPECT_EQ(spec.sonar.range_m, 50.0);
  EXPECT_EQ(spec.observation[7].name, "mate1.rel_phi");
}

TEST(EnvSpecTest, JsonRoundTripsExactly) {
  EpisodeConfig episode;
  episode.delay.loss_probability = 0.1;  // not exact in binary
  episode.delay.warmup = Warmup::kHold;
  episode.gamma = 0.97;
  episode.ring_progress = true;
  const EnvSpec spec = SpecOf("test-a-current", episode);
  const std::string json = SpecToJson(spec);
  auto back = SpecFromJson(json);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(SpecDifference(spec, *back), "");
  EXPECT_EQ(SpecToJson(*back), json);
  EXPECT_EQ(back->episode.delay.loss_probability, 0.1);
  EXPECT_EQ(back->episode.delay.warmup, Warmup::kHold);
  EXPECT_TRUE(back->episode.ring_progress);
  EXPECT_EQ(back->observation_size(), spec.observation_size());
  EXPECT_EQ(back->global_state.size(), spec.global_state.size());
}

// The ring_gaps variant is written only when set: the specs of runs made
// before it read and write back as they were.
TEST(EnvSpecTest, TheRingGapsVariantRoundTripsAndIsAbsentWhenUnset) {
  EpisodeConfig episode;
  const std::string plain = SpecToJson(SpecOf("training", episode));
  EXPECT_EQ(plain.find("ring_gaps"), std::string::npos);
  episode.ring_gaps = true;
  const EnvSpec spec = SpecOf("training", episode);
  EXPECT_EQ(spec.observation_size(), 43);
  auto back = SpecFromJson(SpecToJson(spec));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->episode.ring_gaps);
  EXPECT_EQ(back->observation_size(), 43);
  EXPECT_EQ(SpecDifference(spec, *back), "");
  auto old = SpecFromJson(plain);
  ASSERT_TRUE(old.ok());
  EXPECT_NE(SpecDifference(spec, *old), "");
}

TEST(EnvSpecTest, DifferenceNamesTheFirstDifferingField) {
  EpisodeConfig a, b;
  b.delay.latency = 0;
  b.reward = RewardPreset::kShaped;
  const EnvSpec there = SpecOf("training", a), here = SpecOf("training", b);
  EXPECT_EQ(SpecDifference(there, here), "episode.delay.latency is 2 there but 0 here");
  EXPECT_EQ(SpecDifference(there, here, {"episode.delay"}),
            "episode.reward is \"paper\" there but \"shaped\" here");
  // Layout fields (the step limit here) can be ignored, the number of
  // hunters not.
  const EnvSpec chase = SpecOf("learn-chase", a);
  EXPECT_EQ(SpecDifference(there, chase).rfind("num_hunters is 6 there but 2 here", 0), 0u);
  EpisodeConfig shorter = a;
  shorter.max_steps = 300;
  const EnvSpec short_spec = SpecOf("training", shorter);
  EXPECT_EQ(SpecDifference(there, short_spec), "max_steps is 500 there but 300 here");
  EXPECT_EQ(SpecDifference(there, short_spec, {"max_steps", "episode.max_steps"}), "");
}

TEST(EnvSpecTest, BadJsonIsRefusedNamingTheField) {
  EXPECT_FALSE(SpecFromJson("not json").ok());
  EXPECT_NE(SpecFromJson("{}").status().message().find("env_spec.format"), std::string::npos);
  std::string json = SpecToJson(SpecOf("training", EpisodeConfig{}));
  const std::string key = "\"reward\":\"paper\"";
  json.replace(json.find(key), key.size(), "\"reward\":\"greed\"");
  const absl::Status bad = SpecFromJson(json).status();
  EXPECT_NE(bad.message().find("env_spec.episode"), std::string::npos) << bad;
  EXPECT_NE(bad.message().find("greed"), std::string::npos) << bad;
}

}  // namespace
}  // namespace auvhunt::sim
