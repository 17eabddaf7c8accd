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
  MethodEvalConfig eval;  // its method is --checkpoint
};

int RunEval(const EvalOptions& opt) {
  if (!IsActorsFolder(opt.eval.method)) {
    return Fail("eval", absl::NotFoundError(absl::StrCat("--checkpoint: \"", opt.eval.method,
                                                         "\" is not a folder")));
  }
  if (opt.eval.protocol == "finetune") ReportBlas(true);
  auto result = EvaluateMethod(opt.eval);
  if (!result.ok()) return Fail("eval", result.status());
  for (const auto& note : result->notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  std::printf("checkpoint %s, scenario %s, protocol %s\n", result->description.c_str(),
              result->scenario_name.c_str(), opt.eval.protocol.c_str());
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
  eval->add_option("--checkpoint", e->eval.method, "run folder or checkpoint folder")->required();
  eval->add_option("--scenario", e->eval.scenario,
                   "scenario name or layout file, or a set: gen:SEED:COUNT or a folder of layouts "
                   "(episode e on layout e mod COUNT)")
      ->capture_default_str();
  eval->add_option("--episodes", e->eval.episodes, "episodes")->capture_default_str();
  eval->add_option(
          "--protocol", e->eval.protocol,
          "frozen (deterministic, no learning) | finetune (keep learning, SPEC §5; a DAgger "
          "checkpoint keeps imitating its expert, which labels the test episodes)")
      ->capture_default_str();
  eval->add_option("--server", e->eval.server, "evaluate in remote worlds ADDR[,ADDR]");
  AddServerSecurityFlags(eval, &e->eval.security);
  eval->add_option("--envs", e->eval.envs, "episodes stepped together")->capture_default_str();
  eval->add_option("--threads", e->eval.threads, "threads stepping the batch")
      ->capture_default_str();
  e->eval.episode.Register(eval, sim::EpisodeConfig{});
  eval->callback([=]() { *exit_code = RunEval(*e); });
}

}  // namespace auvhunt::cli
