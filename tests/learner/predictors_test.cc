// State predictors under delay (SPEC §7): exact cases and recorded episodes.
#include "learner/predictors.h"

#include <gtest/gtest.h>

#include <cmath>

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
  sim::ScriptedPolicy policy(env->spec(), world->volume(), config.episode.vehicle);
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

}  // namespace
}  // namespace auvhunt::learner
