// `auvhunt predictors`: state predictors side by side on recorded episodes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/group_predictor.h"
#include "learner/group_state.h"
#include "learner/predictor_eval.h"
#include "learner/predictors.h"
#include "sim/delay.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

struct PredictorOptions {
  std::string scenario = "training";
  EpisodeFlags episode;  // the channel the recorded episodes are replayed through
  int episodes = 20;
  uint64_t seed = sim::kFrozenSeed;
  int train_episodes = 100;    // recorded episodes (other seeds) the learned predictors train on
  int train_steps = 3000;      // their minibatches
  double ssig_epsilon = 0.75;  // ssig's acceptance threshold (paper Table 1)
};

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "auvhunt predictors: %s\n", std::string(status.message()).c_str());
  return 2;
}

// The predictors' position errors by information age, their mean, their
// cost and (ssig) their acceptance, one column each.
void PrintErrorTable(const std::vector<learner::PredictorReport>& reports) {
  std::printf("%-6s %9s", "age", "samples");
  for (const auto& r : reports) std::printf(" %15s", r.name.c_str());
  std::printf("\n");
  for (const auto& [age, samples] : reports.front().samples_by_age) {
    std::printf("%-6d %9d", age, samples);
    for (const auto& r : reports) {
      const auto it = r.mean_error_by_age.find(age);
      if (it == r.mean_error_by_age.end()) {
        std::printf(" %15s", "-");
      } else {
        std::printf(" %15.3f", it->second);
      }
    }
    std::printf("\n");
  }
  std::printf("%-16s", "mean (age >= 1)");
  for (const auto& r : reports) std::printf(" %15.3f", r.mean_error);
  std::printf("\n%-16s", "us / prediction");
  for (const auto& r : reports) std::printf(" %15.3f", r.microseconds_per_prediction);
  std::printf("\n%-16s", "accepted");
  for (const auto& r : reports) {
    if (r.acceptance < 0) {
      std::printf(" %15s", "-");
    } else {
      std::printf(" %14.1f%%", 100 * r.acceptance);
    }
  }
  std::printf("\n");
}

int RunPredictors(const PredictorOptions& opt) {
  auto layouts = geometry::LoadLayoutSet(opt.scenario);
  if (!layouts.ok()) return Fail(layouts.status());
  if (layouts->size() > 1) {
    return Fail(absl::InvalidArgumentError(
        absl::StrCat("--scenario: the predictors are compared on one layout; ", opt.scenario,
                     " is a set of ", layouts->size())));
  }
  const geometry::Layout* layout = &layouts->front();
  auto world = geometry::World::Build(*layout);
  if (!world.ok()) return Fail(world.status());
  sim::BatchConfig config;
  if (auto s = opt.episode.Apply(&config.episode); !s.ok()) return Fail(s);
  config.episode.jitter = true;
  const sim::DelayConfig& delay = config.episode.delay;
  // mlp and ssig predict the whole group from one delay: lossless channels only.
  const bool lossless = sim::IsUniform(config.episode.delay);
  const bool learned = delay.update_period == 1 && delay.latency >= 1 && opt.train_episodes > 0;
  // Episodes of the scripted hunters, which see the same delayed states.
  auto record = [&](uint64_t seed, int count) -> absl::StatusOr<std::vector<sim::RecordedEpisode>> {
    sim::BatchConfig c = config;
    c.seed = seed;
    c.num_envs = std::min(count, 16);
    c.keep_trajectories = count;
    auto recorder = sim::LocalBatchedEnv::Create(*world, c);
    if (!recorder.ok()) return recorder.status();
    sim::ScriptedPolicy policy((*recorder)->spec());
    if (auto r = sim::RunEpisodes(recorder->get(), &policy, count); !r.ok()) return r.status();
    return std::vector<sim::RecordedEpisode>((*recorder)->recorded().begin(),
                                             (*recorder)->recorded().end());
  };
  auto recorded = record(opt.seed, opt.episodes);
  if (!recorded.ok()) return Fail(recorded.status());
  auto reports =
      learner::EvaluatePredictors(*recorded, config.episode.delay, learner::PredictorNames());
  if (!reports.ok()) return Fail(reports.status());
  if (learned && lossless) {
    // The learned ones train on other episodes (seeds below the measured ones).
    auto training = record(opt.seed - 100000, opt.train_episodes);
    if (!training.ok()) return Fail(training.status());
    for (const char* kind : {"mlp", "ssig"}) {
      learner::GroupPredictorConfig gc;
      gc.kind = kind;
      gc.accept_epsilon = opt.ssig_epsilon;
      gc.state_dim = learner::kGroupNumbersPerHunter * static_cast<int>(layout->hunters.size());
      auto report = learner::EvaluateGroupPredictor(*training, *recorded, config.episode.delay,
                                                    layout->volume, gc, opt.train_steps);
      if (!report.ok()) return Fail(report.status());
      reports->insert(reports->end() - 1, *report);  // before oracle
    }
  }
  std::printf(
      "scenario %s, scripted hunters, %zu episodes, delay L=%d P=%d%s: position error (m) by "
      "information age\n\n",
      layout->name.c_str(), recorded->size(), delay.latency, delay.update_period,
      lossless ? ""
               : absl::StrFormat(", loss %g, extra latency 0..%d (every link)",
                                 delay.loss_probability, delay.extra_latency_max)
                     .c_str());
  PrintErrorTable(*reports);
  if (learned && !lossless) {
    std::printf(
        "\nmlp and ssig left out: they predict the whole group from one delay and need a "
        "lossless channel.\n");
  } else if (learned) {
    std::printf(
        "\nmlp and ssig trained on %d other episodes (seeds from %llu), %d minibatches; ssig "
        "falls back to hold when its fit's error is >= %.2f. ssig's time is per group (all "
        "hunters at once); the others' per hunter.\n",
        opt.train_episodes, static_cast<unsigned long long>(opt.seed - 100000), opt.train_steps,
        opt.ssig_epsilon);
  }
  return 0;
}

}  // namespace

void AddPredictorsCommand(CLI::App* app, int* exit_code) {
  auto opt = std::make_shared<PredictorOptions>();
  auto* cmd = app->add_subcommand(
      "predictors", "Position error of the state predictors against the delay, side by side");
  cmd->add_option("--scenario", opt->scenario, "scenario name or layout file")
      ->capture_default_str();
  opt->episode.Register(cmd, sim::EpisodeConfig{});
  cmd->add_option("--episodes", opt->episodes, "recorded episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", opt->seed, "episode seeds")->capture_default_str();
  cmd->add_option("--train-episodes", opt->train_episodes,
                  "episodes the learned predictors (mlp, ssig) train on (0 = leave them out)")
      ->capture_default_str()
      ->check(CLI::Range(0, 5000));
  cmd->add_option("--ssig-epsilon", opt->ssig_epsilon,
                  "ssig accepts a prediction when its latent fit's error is below this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--train-steps", opt->train_steps, "minibatches of the learned predictors")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->callback([=]() { *exit_code = RunPredictors(*opt); });
}

}  // namespace auvhunt::cli
