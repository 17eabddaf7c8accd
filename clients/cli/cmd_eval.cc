// `auvhunt eval`: trained hunters evaluated under a protocol of SPEC §5, in
// the episodes they were trained in.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/method_eval.h"
#include "clients/cli/server_flags.h"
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
  if (!IsActorsFolder(opt.checkpoint)) {
    return Fail("eval", absl::NotFoundError(absl::StrCat("--checkpoint: \"", opt.checkpoint,
                                                         "\" is not a folder")));
  }
  MethodEvalConfig config;
  config.method = opt.checkpoint;
  config.scenario = opt.scenario;
  config.protocol = opt.protocol;
  config.episodes = opt.episodes;
  config.envs = opt.envs;
  config.threads = opt.threads;
  config.server = opt.server;
  config.security = opt.security;
  config.episode = opt.episode;
  if (opt.protocol == "finetune") ReportBlas(true);
  auto result = EvaluateMethod(config);
  if (!result.ok()) return Fail("eval", result.status());
  for (const auto& note : result->notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  std::printf("checkpoint %s, scenario %s, protocol %s\n", result->description.c_str(),
              result->scenario_name.c_str(), opt.protocol.c_str());
  std::printf("%s", sim::FormatSummary(sim::Summarize(result->episodes)).c_str());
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
