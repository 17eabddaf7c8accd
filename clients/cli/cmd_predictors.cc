// `auvhunt predictors`: state predictors side by side on recorded episodes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "clients/cli/commands.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/predictor_eval.h"
#include "learner/predictors.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

struct PredictorOptions {
  std::string scenario = "training";
  int delay = 2;
  int update_period = 1;
  int episodes = 20;
  uint64_t seed = 1000000;
};

int RunPredictors(const PredictorOptions& opt) {
  auto layout = geometry::LoadScenario(opt.scenario);
  if (!layout.ok()) {
    std::fprintf(stderr, "auvhunt predictors: %s\n",
                 std::string(layout.status().message()).c_str());
    return 2;
  }
  auto world = geometry::World::Build(*layout);
  if (!world.ok()) {
    std::fprintf(stderr, "auvhunt predictors: %s\n", std::string(world.status().message()).c_str());
    return 2;
  }
  sim::BatchConfig config;
  config.num_envs = std::min(opt.episodes, 16);
  config.seed = opt.seed;
  config.keep_trajectories = opt.episodes;
  config.episode.jitter = true;
  config.episode.delay.latency = opt.delay;
  config.episode.delay.update_period = opt.update_period;
  auto env = sim::LocalBatchedEnv::Create(*world, config);
  if (!env.ok()) {
    std::fprintf(stderr, "auvhunt predictors: %s\n", std::string(env.status().message()).c_str());
    return 2;
  }
  // Episodes of the scripted hunters, which see the same delayed states.
  sim::ScriptedPolicy policy((*env)->spec(), layout->volume, config.episode.vehicle);
  if (auto r = sim::RunEpisodes(env->get(), &policy, opt.episodes); !r.ok()) {
    std::fprintf(stderr, "auvhunt predictors: %s\n", std::string(r.status().message()).c_str());
    return 2;
  }
  std::vector<sim::RecordedEpisode> recorded((*env)->recorded().begin(), (*env)->recorded().end());
  auto reports =
      learner::EvaluatePredictors(recorded, config.episode.delay, learner::PredictorNames());
  if (!reports.ok()) {
    std::fprintf(stderr, "auvhunt predictors: %s\n",
                 std::string(reports.status().message()).c_str());
    return 2;
  }
  std::printf(
      "scenario %s, scripted hunters, %zu episodes, delay L=%d P=%d: position error (m) by "
      "information age\n\n",
      layout->name.c_str(), recorded.size(), opt.delay, opt.update_period);
  std::printf("%-6s %9s", "age", "samples");
  for (const auto& r : *reports) std::printf(" %15s", r.name.c_str());
  std::printf("\n");
  for (const auto& [age, samples] : reports->front().samples_by_age) {
    std::printf("%-6d %9d", age, samples);
    for (const auto& r : *reports) std::printf(" %15.3f", r.mean_error_by_age.at(age));
    std::printf("\n");
  }
  std::printf("%-16s", "mean (age >= 1)");
  for (const auto& r : *reports) std::printf(" %15.3f", r.mean_error);
  std::printf("\n%-16s", "us / prediction");
  for (const auto& r : *reports) std::printf(" %15.3f", r.microseconds_per_prediction);
  std::printf("\n");
  return 0;
}

}  // namespace

void AddPredictorsCommand(CLI::App* app, int* exit_code) {
  auto opt = std::make_shared<PredictorOptions>();
  auto* cmd = app->add_subcommand(
      "predictors", "Position error of the state predictors against the delay, side by side");
  cmd->add_option("--scenario", opt->scenario, "scenario name or layout file")
      ->capture_default_str();
  cmd->add_option("--delay", opt->delay, "acoustic latency L in steps")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  cmd->add_option("--update-period", opt->update_period, "collaborator update period")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--episodes", opt->episodes, "recorded episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", opt->seed, "episode seeds")->capture_default_str();
  cmd->callback([=]() { *exit_code = RunPredictors(*opt); });
}

}  // namespace auvhunt::cli
