// `auvhunt eval`: trained hunters evaluated under a protocol of SPEC §5, in
// the episodes they were trained in.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/server_flags.h"
#include "learner/checkpoint.h"
#include "learner/exported_actor.h"
#include "learner/trainer.h"
#include "sim/evaluation.h"

namespace auvhunt::cli {
namespace {

int Fail(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "auvhunt %s: %s\n", what.c_str(), std::string(status.message()).c_str());
  return 2;
}

struct EvalOptions {
  std::string checkpoint;
  std::string scenario = "test-a";
  int episodes = 1000;
  std::string protocol = "frozen";
  std::string server;
  wire::ClientSecurity security;
  int envs = 16;
  int threads = 1;
  EpisodeFlags episode;
};

int RunEval(const EvalOptions& opt) {
  auto actors = LoadActors(opt.checkpoint, opt.episode);
  if (!actors.ok()) return Fail("eval", actors.status());
  for (const auto& note : actors->notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  const learner::ActorInfo& info = actors->actor.info();
  StackConfig sc;
  sc.scenario = opt.scenario;
  sc.server = opt.server;
  sc.security = opt.security;
  sc.batch.num_envs = std::max(1, std::min(opt.envs, opt.episodes));
  sc.batch.num_threads = std::max(0, opt.threads - 1);
  sc.batch.episode = actors->episode;
  if (auto s = ApplyProtocol(opt.protocol, &sc.batch); !s.ok()) return Fail("eval", s);
  // A learned predictor keeps learning only under the finetune protocol.
  sc.predictor = info.predictor;
  sc.predictor_checkpoint = actors->checkpoint;
  sc.residual_base = info.residual_base;
  sc.residual_scale = info.residual_scale;
  sc.learn_predictor = opt.protocol == "finetune";
  auto stack = BuildEnvStack(sc);
  if (!stack.ok()) return Fail("eval", stack.status());
  if (auto s = CheckActorsServe(*actors, **stack); !s.ok()) return Fail("eval", s);
  std::vector<sim::EpisodeSummary> episodes;
  if (opt.protocol == "frozen") {
    learner::LearnedPolicy policy(actors->actor);
    auto results = sim::RunEpisodes((*stack)->env(), &policy, opt.episodes);
    if (!results.ok()) return Fail("eval", results.status());
    episodes = *results;
  } else {
    ReportBlas(true);
    auto tc = learner::ReadTrainConfig(actors->checkpoint);
    if (!tc.ok()) return Fail("eval", tc.status());
    tc->scenario = (*stack)->scenario_name;
    tc->out_dir = opt.checkpoint + "/finetune-" + (*stack)->scenario_name;
    tc->episode = sc.batch.episode;
    tc->checkpoint_every = 0;
    // A DAgger run keeps learning by its rule: its expert labels the test episodes.
    if (!tc->dagger.expert_name.empty()) {
      auto expert = ScriptedByFlag("the checkpoint's dagger", tc->dagger.expert_name,
                                   *(*stack)->env(), (*stack)->layout.capture);
      if (!expert.ok()) return Fail("eval", expert.status());
      tc->dagger.expert = *std::move(expert);
      std::fprintf(stderr, "finetune: %s labels the test episodes and the actors keep imitating\n",
                   tc->dagger.expert_name.c_str());
    }
    auto result = learner::Finetune((*stack)->env(), actors->checkpoint, opt.episodes, *tc);
    if (!result.ok()) return Fail("eval", result.status());
    episodes = result->summaries;
  }
  std::printf("checkpoint %s (%s trained on %s), scenario %s, protocol %s\n",
              actors->checkpoint.c_str(), info.algorithm.c_str(), info.scenario.c_str(),
              (*stack)->scenario_name.c_str(), opt.protocol.c_str());
  std::printf("%s", sim::FormatSummary(sim::Summarize(episodes)).c_str());
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App* app, int* exit_code) {
  auto e = std::make_shared<EvalOptions>();
  auto* eval = app->add_subcommand(
      "eval",
      "Evaluate trained hunters and print the summary table (the checkpoint's delay, channel, "
      "reward and observation variant are adopted; episode flags given override them)");
  eval->add_option("--checkpoint", e->checkpoint, "run folder or checkpoint folder")->required();
  eval->add_option("--scenario", e->scenario,
                   "scenario name or layout file, or a set: gen:SEED:COUNT or a folder of layouts "
                   "(episode e on layout e mod COUNT)")
      ->capture_default_str();
  eval->add_option("--episodes", e->episodes, "episodes")->capture_default_str();
  eval->add_option(
          "--protocol", e->protocol,
          "frozen (deterministic, no learning) | finetune (keep learning, SPEC §5; a DAgger "
          "checkpoint keeps imitating its expert, which labels the test episodes)")
      ->capture_default_str();
  eval->add_option("--server", e->server, "evaluate in remote worlds ADDR[,ADDR]");
  AddServerSecurityFlags(eval, &e->security);
  eval->add_option("--envs", e->envs, "episodes stepped together")->capture_default_str();
  eval->add_option("--threads", e->threads, "threads stepping the batch")->capture_default_str();
  e->episode.Register(eval, sim::EpisodeConfig{});
  eval->callback([=]() { *exit_code = RunEval(*e); });
}

}  // namespace auvhunt::cli
