// Jump-start: the guide acts for the first H steps of every training
// episode and hands over to the learner at H; H drops as the learner
// succeeds; the trainer keeps H in its checkpoints.
#include "learner/jump_start.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/scenarios.h"
#include "learner/checkpoint.h"
#include "learner/trainer.h"
#include "sim/local_batched_env.h"

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;
constexpr float kGuideAction = 0.25f;

// A guide that always asks for the same action, counting its calls.
struct ConstantGuide : sim::Policy {
  int calls = 0;
  void Act(const sim::BatchStep& step, std::vector<float>* actions) override {
    ++calls;
    actions->assign(step.observation.size() / 40 * 3, kGuideAction);
  }
};

// Records the actions of every step with the step's index in its episode.
class RecordingEnv : public sim::BatchedEnv {
 public:
  explicit RecordingEnv(sim::BatchedEnv* inner) : inner_(inner) {}
  const sim::EnvSpec& spec() const override { return inner_->spec(); }
  int num_envs() const override { return inner_->num_envs(); }
  absl::Status Reset(sim::BatchStep* out) override { return inner_->Reset(out); }
  absl::Status ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) override {
    return inner_->ResetEnvs(envs, out);
  }
  absl::Status Step(const std::vector<float>& actions, sim::BatchStep* out) override {
    steps.push_back({t_, actions[0]});  // env 0, hunter 0, du
    absl::Status s = inner_->Step(actions, out);
    ++t_;
    for (const auto& e : out->ended) {
      if (e.env == 0) t_ = 0;
    }
    return s;
  }
  std::vector<std::pair<int, float>> steps;  // (step in the episode, action)

 private:
  sim::BatchedEnv* inner_;
  int t_ = 0;
};

TEST(JumpStartTest, TheGuideHandsOverAtH) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig batch;
  batch.episode.max_steps = 12;
  batch.episode.jitter = true;
  auto local = *sim::LocalBatchedEnv::Create(world, batch);
  RecordingEnv env(local.get());
  auto guide = std::make_shared<ConstantGuide>();
  TrainConfig config;
  config.out_dir = ::testing::TempDir() + "/jump_start_run";
  fs::remove_all(config.out_dir);
  config.episodes = 4;
  config.warmup_steps = 1000;  // random actions throughout: never exactly the guide's
  config.replay_capacity = 1000;
  config.eval_every = 0;
  config.progress = false;
  config.sac.hidden = 8;
  config.jump_start.guide = guide;
  config.jump_start.steps = 5;
  auto result = Train(&env, nullptr, config);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_FALSE(env.steps.empty());
  int guided = 0, learned = 0;
  for (const auto& [t, action] : env.steps) {
    if (t < 5) {
      EXPECT_EQ(action, kGuideAction) << "step " << t;
      ++guided;
    } else {
      EXPECT_NE(action, kGuideAction) << "step " << t;
      ++learned;
    }
  }
  EXPECT_GT(guided, 0);
  EXPECT_GT(learned, 0);
  // Called every step, so its memory is current after the handover too.
  EXPECT_EQ(guide->calls, static_cast<int>(env.steps.size()));
  EXPECT_EQ(result->guide_handover, 5);
  auto counters = ReadCounters(*LatestCheckpoint(config.out_dir));
  ASSERT_TRUE(counters.ok());
  EXPECT_EQ(counters->guide_handover, 5);
}

sim::BatchStep Ended(std::vector<sim::Outcome> outcomes) {
  sim::BatchStep step;
  for (size_t k = 0; k < outcomes.size(); ++k) {
    sim::EpisodeSummary e;
    e.env = static_cast<int>(k);
    e.outcome = outcomes[k];
    step.ended.push_back(e);
  }
  return step;
}

TEST(JumpStartTest, HDropsWhenTheWindowSucceedsAndTheWindowStartsAgain) {
  JumpStartConfig config;
  config.guide = std::make_shared<ConstantGuide>();
  config.steps = 10;
  config.drop = 4;
  config.window = 4;
  config.drop_success = 0.5;
  JumpStart js(config, 2);
  const sim::Outcome c = sim::Outcome::kCapture, x = sim::Outcome::kEvaderEscape;
  js.Advance(Ended({x, c}));
  js.Advance(Ended({x, x}));
  EXPECT_EQ(js.handover(), 10);  // 1 of 4
  js.Advance(Ended({c, c}));     // the window slides to x x c c: 2 of 4
  EXPECT_EQ(js.handover(), 6);
  EXPECT_EQ(js.SaveWindow(), "1");  // cleared at the drop; the second capture starts it again
  js.Advance(Ended({c}));
  js.Advance(Ended({c}));
  EXPECT_EQ(js.handover(), 6);  // 3 episodes: the window is not full yet
  js.Advance(Ended({c}));
  EXPECT_EQ(js.handover(), 2);
  for (int i = 0; i < 4; ++i) js.Advance(Ended({c}));
  EXPECT_EQ(js.handover(), 0);  // the floor
  js.Restore(8, "0101");
  EXPECT_EQ(js.handover(), 8);
  EXPECT_EQ(js.SaveWindow(), "0101");
}

TEST(JumpStartTest, StepsOutsideTheEpisodeAreRefused) {
  JumpStartConfig config;
  config.guide = std::make_shared<ConstantGuide>();
  config.steps = 501;
  const absl::Status s = config.Validate(500);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("guide_steps"), std::string::npos) << s;
  config.steps = 500;
  EXPECT_TRUE(config.Validate(500).ok());
  config.guide = nullptr;
  config.steps = -3;
  EXPECT_TRUE(config.Validate(500).ok());  // no guide, nothing to check
}

}  // namespace
}  // namespace auvhunt::learner
