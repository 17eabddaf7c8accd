// RunSpec: its JSON round trip, its refusals by dotted field, and its
// difference.
#include "runs/run_spec.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "learner/curriculum.h"

namespace auvhunt::runs {
namespace {

RunSpec MaddpgSpec() {
  RunSpec spec;
  spec.scenario = "gen:5000000:6";
  spec.num_envs = 4;
  spec.episode.delay.latency = 3;
  spec.episode.delay.loss_probability = 0.1 + 0.2;  // not a short decimal
  spec.episode.relative_bearing = true;
  spec.learner.algorithm = learner::Algorithm::kMaddpg;
  spec.learner.seed = 987654321ULL;
  spec.learner.max_wall_s = 1.0 / 3.0;
  spec.learner.sac.hidden = 64;
  spec.learner.sac.critic = learner::CriticInput::kJoint;
  spec.learner.sac.layout = learner::NetworkLayout::kEnsemble;
  spec.learner.maddpg.noise_start = 0.25;
  spec.stack.dagger_expert = "scripted-v2";
  spec.stack.demos = "team.demos";
  spec.stack.demo_fraction = 0.25;
  return spec;
}

RunSpec MappoSpec() {
  RunSpec spec;
  spec.learner.algorithm = learner::Algorithm::kMappo;
  spec.learner.mappo.env_steps = 8000000;
  spec.learner.mappo.entropy_coef = 1e-3;
  spec.stack.predictor = "dead_reckoning";
  spec.curriculum = learner::DefaultCaptureLadder();
  spec.episode.team_potential = true;
  spec.episode.reward = sim::RewardPreset::kTeam;
  return spec;
}

TEST(RunSpecTest, RoundTripsThroughJsonExactly) {
  for (const RunSpec& spec : {RunSpec(), MaddpgSpec(), MappoSpec()}) {
    ASSERT_TRUE(spec.Validate().ok()) << spec.Validate();
    const std::string json = RunSpecToJson(spec);
    auto back = RunSpecFromJson(json);
    ASSERT_TRUE(back.ok()) << back.status() << "\n" << json;
    EXPECT_EQ(RunSpecDifference(spec, *back), "");
    EXPECT_EQ(RunSpecToJson(*back), json);
  }
  auto back = RunSpecFromJson(RunSpecToJson(MaddpgSpec()));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->episode.delay.loss_probability, 0.1 + 0.2);  // bit for bit
  EXPECT_EQ(back->learner.max_wall_s, 1.0 / 3.0);
  EXPECT_EQ(back->learner.seed, 987654321ULL);
  EXPECT_EQ(back->learner.sac.layout, learner::NetworkLayout::kEnsemble);
  EXPECT_EQ(back->stack.demos, "team.demos");
  auto mappo = RunSpecFromJson(RunSpecToJson(MappoSpec()));
  ASSERT_TRUE(mappo.ok());
  ASSERT_TRUE(mappo->curriculum.has_value());
  EXPECT_EQ(mappo->curriculum->name, "capture");
  EXPECT_EQ(mappo->curriculum->levels.size(), learner::DefaultCaptureLadder().levels.size());
}

TEST(RunSpecTest, AKeyLeftOutIsTheDefault) {
  auto spec = RunSpecFromJson(R"({"learner": {"algorithm": "mappo", "mappo": {"clip": 0.1}}})");
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->scenario, "training");
  EXPECT_EQ(spec->learner.algorithm, learner::Algorithm::kMappo);
  EXPECT_EQ(spec->learner.mappo.clip, 0.1);
  EXPECT_EQ(spec->learner.mappo.rollout_steps, learner::MappoConfig().rollout_steps);
  EXPECT_TRUE(spec->Validate().ok()) << spec->Validate();
}

// A spec written before the hunters' renames names them by their earlier
// names; it reads as today's, so it equals the spec the same flags make now.
TEST(RunSpecTest, TheHuntersEarlierNamesReadAsTodays) {
  auto spec = RunSpecFromJson(
      R"({"stack": {"residual_base": "scripted", "guide": "", "dagger_expert": "ompl"}})");
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->stack.residual_base, "scripted-v1");
  EXPECT_EQ(spec->stack.dagger_expert, "ompl-v1");
  EXPECT_EQ(spec->stack.guide, "");
  auto today = RunSpecFromJson(R"({"stack": {"residual_base": "scripted-v1"}})");
  ASSERT_TRUE(today.ok());
  EXPECT_EQ(RunSpecToJson(*RunSpecFromJson(R"({"stack": {"residual_base": "scripted"}})")),
            RunSpecToJson(*today));
}

TEST(RunSpecTest, ParseErrorsNameTheDottedField) {
  const std::pair<std::string, std::string> bad[] = {
      {"[1]", "run_spec: must be a JSON object"},
      {"{", "run_spec: not JSON"},
      {R"({"format": "auvhunt.run_spec.v0"})", "format: "},
      {R"({"scenery": "training"})", "scenery: unknown key"},
      {R"({"num_envs": "eight"})", "num_envs: must be an integer"},
      {R"({"num_envs": 1e3})", "num_envs: must be an integer"},
      {R"({"learner": {"algorithm": "q-learning"}})", "learner.algorithm: unknown \"q-learning\""},
      {R"({"learner": {"episodes": 99999999999}})", "learner.episodes: out of range"},
      {R"({"learner": {"seed": -1}})", "learner.seed: must be >= 0"},
      {R"({"learner": {"sac": {"hiden": 64}}})", "learner.sac.hiden: unknown key"},
      {R"({"learner": {"sac": {"critic": "telepathy"}}})", "learner.sac.critic: "},
      {R"({"learner": {"sac": {"hidden": true}}})", "learner.sac.hidden: must be an integer"},
      {R"({"learner": {"mappo": {"clip": 0.1}}})", "learner.mappo: not read by sac"},
      {R"({"learner": {"algorithm": "mappo", "maddpg": {}}})", "learner.maddpg: not read by mappo"},
      {R"({"stack": {"guide": 3}})", "stack.guide: must be a string"},
      {R"({"stack": []})", "stack: must be an object"},
      {R"({"episode": {"reward": "shaped"}})", "episode: "},
      {R"({"curriculum": {"levels": [{"hunters": 2}]}})", "curriculum: levels[0]"},
  };
  for (const auto& [json, message] : bad) {
    auto spec = RunSpecFromJson(json);
    ASSERT_FALSE(spec.ok()) << json;
    EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument) << json;
    EXPECT_EQ(std::string(spec.status().message()).rfind(message, 0), 0u)
        << json << ": " << spec.status().message();
  }
}

TEST(RunSpecTest, ValidateNamesTheDottedField) {
  struct Case {
    const char* field;
    std::function<void(RunSpec*)> change;
  };
  const std::vector<Case> cases = {
      {"scenario", [](RunSpec* s) { s->scenario.clear(); }},
      {"backend", [](RunSpec* s) { s->backend = "raytracer"; }},
      {"num_envs", [](RunSpec* s) { s->num_envs = 0; }},
      {"episode.delay.loss_probability", [](RunSpec* s) { s->episode.delay.loss_probability = 1; }},
      {"learner.episodes", [](RunSpec* s) { s->learner.episodes = -2; }},
      {"learner.eval_episodes", [](RunSpec* s) { s->learner.eval_episodes = 2000000000; }},
      {"learner.max_wall_s", [](RunSpec* s) { s->learner.max_wall_s = -60; }},
      {"learner.sac.hidden", [](RunSpec* s) { s->learner.sac.hidden = -1; }},
      {"learner.sac.actor_lr", [](RunSpec* s) { s->learner.sac.actor_lr = 5; }},
      {"learner.maddpg.noise_start",
       [](RunSpec* s) {
         s->learner.algorithm = learner::Algorithm::kMaddpg;
         s->learner.maddpg.noise_start = -1;
       }},
      {"learner.mappo.clip",
       [](RunSpec* s) {
         s->learner.algorithm = learner::Algorithm::kMappo;
         s->learner.mappo.clip = 2;
       }},
      {"stack.predictor", [](RunSpec* s) { s->stack.predictor = "crystal-ball"; }},
      {"stack.guide", [](RunSpec* s) { s->stack.guide = "scripted-v9"; }},
      {"stack.residual_scale",
       [](RunSpec* s) {
         s->stack.residual_base = "scripted";
         s->stack.residual_scale = 0;
       }},
      {"stack.dagger_expert",
       [](RunSpec* s) {
         s->stack.dagger_expert = "scripted-v2";
         s->stack.guide = "scripted";
       }},
      {"stack.demos",
       [](RunSpec* s) {
         s->stack.demos = "team.demos";
         s->stack.residual_base = "scripted";
       }},
      {"stack.actor_input_norm", [](RunSpec* s) { s->stack.actor_input_norm = true; }},
      {"stack.bc_weight",
       [](RunSpec* s) {
         s->stack.dagger_expert = "scripted-v2";
         s->stack.dagger_sac = true;
       }},
      {"stack.demo_fraction", [](RunSpec* s) { s->stack.demo_fraction = 1.5; }},
      {"stack.record_demos_with", [](RunSpec* s) { s->stack.record_demos_with = "scripted-v9"; }},
      {"stack.record_demos_with",
       [](RunSpec* s) {
         s->stack.record_demos_with = "scripted-v2";
         s->stack.demos = "team.demos";
       }},
      {"stack.record_demos_episodes",
       [](RunSpec* s) {
         s->stack.record_demos_with = "scripted-v2";
         s->stack.record_demos_episodes = 0;
       }},
      {"learner.algorithm",
       [](RunSpec* s) {
         s->learner.algorithm = learner::Algorithm::kMappo;
         s->stack.guide = "scripted";
       }},
      {"curriculum.promote_at",
       [](RunSpec* s) {
         s->curriculum = learner::DefaultCaptureLadder();
         s->curriculum->promote_at = 0;
       }},
  };
  for (const Case& c : cases) {
    RunSpec spec;
    c.change(&spec);
    const absl::Status s = spec.Validate();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_EQ(std::string(s.message()).rfind(std::string(c.field) + ":", 0), 0u)
        << c.field << ": " << s.message();
  }
}

TEST(RunSpecTest, DifferenceNamesTheFirstFieldAndHonoursIgnored) {
  RunSpec there, here;
  EXPECT_EQ(RunSpecDifference(there, here), "");
  here.learner.sac.hidden = 128;
  here.learner.max_wall_s = 60;
  EXPECT_EQ(RunSpecDifference(there, here), "learner.max_wall_s is 0.0 there but 60.0 here");
  EXPECT_EQ(RunSpecDifference(there, here, {"learner.max_wall_s"}),
            "learner.sac.hidden is 256 there but 128 here");
}

}  // namespace
}  // namespace auvhunt::runs
