// `auvhunt demos`: record what the scripted or OMPL hunters do, from the
// world's view, for training from demonstrations
// (docs/model.md#learning-from-the-scripted-hunters).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "clients/cli/commands.h"
#include "clients/cli/demo_recording.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/methods.h"
#include "clients/cli/policy_flags.h"
#include "learner/demo_file.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

struct DemosOptions {
  std::string policy = "scripted-v2";  // the best hunters, as run's default
  std::string scenario = "training";
  int episodes = 200;
  std::string out;
  std::string predictor_from;
  int envs = 16;
  EpisodeFlags episode;
  bool quiet = false;
  std::string command;
};

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "auvhunt demos: %s\n", std::string(status.message()).c_str());
  return 2;
}

int RunDemos(const DemosOptions& opt) {
  StackConfig sc;
  sc.scenario = opt.scenario;
  sc.batch.episode.reward = sim::RewardPreset::kShaped;  // as `train`
  if (auto s = opt.episode.Apply(&sc.batch.episode); !s.ok()) return Fail(s);
  DemoRecording r;
  r.policy = opt.policy;
  r.episodes = opt.episodes;
  r.envs = opt.envs;
  r.predictor_from = opt.predictor_from;
  r.command = opt.command;
  r.quiet = opt.quiet;
  auto recorded = RecordDemoSet(sc, r);
  if (!recorded.ok()) return Fail(recorded.status());
  const learner::DemoSet& demos = *recorded;
  if (auto s = learner::WriteDemos(opt.out, demos); !s.ok()) return Fail(s);
  std::printf("%s: %zu episodes of %s on %s, %lld transitions, %d captured (%.1f %%)\n",
              opt.out.c_str(), demos.episodes.size(), opt.policy.c_str(),
              demos.header.scenario.c_str(), static_cast<long long>(demos.rows()),
              demos.successes(), 100.0 * demos.successes() / demos.episodes.size());
  return 0;
}

}  // namespace

void AddDemosCommand(CLI::App* app, int* exit_code) {
  auto o = std::make_shared<DemosOptions>();
  auto* demos = app->add_subcommand(
      "demos",
      "Record demonstrations of the scripted or OMPL hunters for `train --demos` (episode seeds "
      "2000000 + e, start jitter on, every outcome kept; "
      "docs/model.md#learning-from-the-scripted-hunters)");
  ReadsEarlierPolicyNames(
      demos->add_option("--policy", o->policy,
                        MethodHelp({MethodKind::kScripted, MethodKind::kPlanner})))
      ->capture_default_str();
  demos
      ->add_option("--scenario", o->scenario,
                   "scenario name or layout file, or a set: gen:SEED:COUNT or a folder of layouts "
                   "(episode e on layout e mod COUNT)")
      ->capture_default_str();
  demos->add_option("--episodes", o->episodes, "episodes to record")->capture_default_str();
  demos->add_option("--out", o->out, "demo file to write")->required();
  demos->add_option("--predictor-from", o->predictor_from,
                    "checkpoint of a trained ssig/mlp predictor that renders the demos for runs "
                    "with that predictor (otherwise they see the hold view)");
  demos->add_option("--envs", o->envs, "episodes stepped together")->capture_default_str();
  sim::EpisodeConfig defaults;
  defaults.reward = sim::RewardPreset::kShaped;
  o->episode.Register(demos, defaults,
                      "default shaped, as train's default preset (cpu-budget); the presets "
                      "that take demos (bootstrap, bootstrap-dagger) train on --reward team");
  demos->add_flag("-q,--quiet", o->quiet, "no progress line");
  demos->callback([=]() {
    std::vector<std::string> args;
    for (const auto* opt : demos->get_options()) {
      if (opt->count() == 0 || opt->get_name() == "--help") continue;
      if (opt->get_type_size() == 0) {
        args.push_back(opt->get_name());
      } else {
        args.push_back(absl::StrCat(opt->get_name(), " ", absl::StrJoin(opt->results(), " ")));
      }
    }
    o->command = absl::StrCat("auvhunt demos ", absl::StrJoin(args, " "));
    *exit_code = RunDemos(*o);
  });
}

}  // namespace auvhunt::cli
