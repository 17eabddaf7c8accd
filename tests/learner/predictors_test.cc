// State predictors under delay (docs/model.md#the-predictor-slot): exact cases
// and recorded episodes.
#include "learner/predictors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "geometry/scenarios.h"
#include "learner/predictor_eval.h"
#include "sim/evaluation.h"
#include "sim/scripted_policy.h"

namespace auvhunt::learner {
namespace {

// A vehicle turning at a constant rate and speed, sampled each second.
sim::VehicleState Circle(int t) {
  const double u = 2.0, r = 0.1, psi0 = 0.3;
  sim::VehicleState s;
  const double psi = psi0 + r * t;
  s.position = sim::Vec3(100 + u / r * (std::sin(psi) - std::sin(psi0)),
                         100 + u / r * (std::cos(psi0) - std::cos(psi)), 50 + 0.5 * t);
  s.heading = psi;
  s.u = u;
  s.r = r;
  s.w = 0.5;
  return s;
}

TEST(PredictorsTest, DeadReckoningIsExactForAConstantTurn) {
  for (const char* name : {"dead_reckoning", "kalman"}) {
    auto p = *MakePredictor(name);
    for (int t = 0; t <= 10; ++t) p->Receive(Packet{t, Circle(t)});
    const double error = (p->Predict(14, Circle(14)).position - Circle(14).position).norm();
    EXPECT_LT(error, std::string(name) == "kalman" ? 0.05 : 1e-9) << name;
  }
  auto hold = *MakePredictor("hold");
  hold->Receive(Packet{10, Circle(10)});
  EXPECT_EQ(hold->Predict(14, Circle(14)).position, Circle(10).position);
  auto oracle = *MakePredictor("oracle");
  EXPECT_EQ(oracle->Predict(14, Circle(14)).position, Circle(14).position);
  EXPECT_FALSE(MakePredictor("crystal_ball").ok());
}

TEST(PredictorsTest, OnRecordedEpisodesDeadReckoningBeatsHold) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig config;
  config.num_envs = 4;
  config.keep_trajectories = 4;
  config.episode.jitter = true;
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  sim::ScriptedPolicy policy(env->spec());
  ASSERT_TRUE(sim::RunEpisodes(env.get(), &policy, 4).ok());
  std::vector<sim::RecordedEpisode> recorded(env->recorded().begin(), env->recorded().end());
  for (int latency : {2, 4}) {
    const sim::DelayConfig delay{latency, 1, sim::Warmup::kTrue};
    auto reports = EvaluatePredictors(recorded, delay, PredictorNames());
    ASSERT_TRUE(reports.ok()) << reports.status();
    std::map<std::string, double> error;
    for (const auto& r : *reports) error[r.name] = r.mean_error;
    EXPECT_GT(error["hold"], 0.5) << "hunters move";
    EXPECT_LT(error["dead_reckoning"], 0.5 * error["hold"]) << latency;
    EXPECT_LT(error["kalman"], 0.5 * error["hold"]) << latency;
    EXPECT_EQ(error["oracle"], 0.0);
    // Every prediction is made at the configured age.
    EXPECT_EQ(reports->front().samples_by_age.begin()->first, latency);
  }
}

// Episodes of the scripted hunters in one env, each stepped to its end, with
// the number of (link, step) views at each information age from step
// `from` on, as the environment reported them.
struct RecordedWithAges {
  std::vector<sim::RecordedEpisode> episodes;
  std::map<int, int> views_by_age;
};

RecordedWithAges RecordOneByOne(const sim::BatchConfig& config, int episodes, int from) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  sim::ScriptedPolicy policy(env->spec());
  RecordedWithAges out;
  sim::BatchStep step;
  std::vector<float> actions;
  for (int e = 0; e < episodes; ++e) {
    EXPECT_TRUE(env->ResetEnvsAs({0}, {e}, &step).ok());
    for (int t = 1; !step.terminated[0] && !step.truncated[0]; ++t) {
      policy.Act(step, &actions);
      EXPECT_TRUE(env->StepWithoutReset(actions, &step).ok());
      if (t < from) continue;
      for (float age : step.information_age) out.views_by_age[static_cast<int>(age)]++;
    }
  }
  out.episodes.assign(env->recorded().begin(), env->recorded().end());
  return out;
}

// On a lossy channel every link is replayed as the episode saw it: the ages
// of the predictions are exactly the environment's per-link ages.
TEST(PredictorEvalTest, ALossyChannelIsReplayedLinkByLink) {
  const sim::DelayConfig delay{2, 1, sim::Warmup::kTrue, /*loss_probability=*/0.4,
                               /*extra_latency_max=*/2};
  sim::BatchConfig config;
  config.keep_trajectories = 3;
  config.seed = 40;
  config.episode.jitter = true;
  config.episode.max_steps = 80;
  config.episode.delay = delay;
  const RecordedWithAges recorded = RecordOneByOne(config, 3, delay.latency);
  ASSERT_EQ(recorded.episodes.size(), 3u);

  auto reports = EvaluatePredictors(recorded.episodes, delay, {"hold", "oracle"});
  ASSERT_TRUE(reports.ok()) << reports.status();
  EXPECT_EQ(reports->front().samples_by_age, recorded.views_by_age);
  EXPECT_GT(recorded.views_by_age.rbegin()->first, sim::MaxAge(delay)) << "packets were lost";
  EXPECT_GT(reports->front().mean_error, 0.5);
  EXPECT_EQ(reports->back().mean_error, 0.0);

  // The same episodes replayed as if the channel were lossless: one view per
  // hunter and step, all at age L.
  const sim::DelayConfig lossless{delay.latency, 1, sim::Warmup::kTrue};
  auto uniform = EvaluatePredictors(recorded.episodes, lossless, {"hold"});
  ASSERT_TRUE(uniform.ok()) << uniform.status();
  int steps = 0;
  for (const auto& e : recorded.episodes) steps += e.summary.steps + 1 - delay.latency;
  EXPECT_EQ(uniform->front().samples_by_age, (std::map<int, int>{{delay.latency, 6 * steps}}));
}

TEST(PredictorEvalTest, BadChannelsAreRefusedNamingTheField) {
  const std::vector<sim::RecordedEpisode> none;
  const sim::DelayConfig no_period{2, 0, sim::Warmup::kTrue};
  const absl::Status period = EvaluatePredictors(none, no_period, {"hold"}).status();
  EXPECT_EQ(period.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(period.message().find("delay.update_period"), std::string::npos) << period;

  GroupPredictorConfig group;
  group.kind = "mlp";
  for (const auto& [lossy, field] :
       {std::pair{sim::DelayConfig{2, 1, sim::Warmup::kTrue, 0.1, 0}, "delay.loss_probability"},
        std::pair{sim::DelayConfig{2, 1, sim::Warmup::kTrue, 0.0, 3}, "delay.extra_latency_max"}}) {
    const absl::Status s =
        EvaluateGroupPredictor(none, none, lossy, geometry::Box{}, group, 0).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(s.message().find(field), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace auvhunt::learner
