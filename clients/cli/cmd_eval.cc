// `auvhunt eval`: trained hunters evaluated under a protocol of
// docs/model.md#evaluation-protocols, in the episodes they were trained in.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/method_eval.h"
#include "clients/cli/server_flags.h"
#include "common/atomic_file.h"
#include "nlohmann/json.hpp"
#include "sim/evaluation.h"
#include "sim/outcome.h"

namespace auvhunt::cli {
namespace {

int Fail(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "auvhunt %s: %s\n", what.c_str(), std::string(status.message()).c_str());
  return 2;
}

struct EvalOptions {
  MethodEvalConfig eval;      // its method is --checkpoint
  std::string progress_file;  // rewritten with the episodes done while it runs
  std::string summary_json;   // the summary as JSON, at the end
};

// Rewrites `path` with {"episodes_done", "episodes"} at most every 0.2 s (and
// for the last episode), from the frozen episodes' steps.
class ProgressFile {
 public:
  ProgressFile(std::string path, int episodes) : path_(std::move(path)), episodes_(episodes) {
    Write();
  }
  void operator()(const sim::BatchStep& step) {
    for (const auto& e : step.ended) done_ += e.episode < episodes_;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200) && done_ < episodes_) return;
    last_ = now;
    Write();
  }

 private:
  void Write() {
    const nlohmann::json j = {{"episodes_done", std::min(done_, episodes_)},
                              {"episodes", episodes_}};
    (void)WriteFileAtomically(path_, j.dump() + "\n");  // progress is best effort
  }
  std::string path_;
  int episodes_, done_ = 0;
  std::chrono::steady_clock::time_point last_{};
};

// What `auvhunt eval` prints, as JSON (the learner service's Evaluate).
nlohmann::json SummaryJson(const EvalOptions& opt, const MethodEvalResult& result) {
  const sim::EvaluationSummary s = sim::Summarize(result.episodes);
  nlohmann::json outcomes = nlohmann::json::object();
  for (int k = 0; k < sim::kNumOutcomes; ++k) {
    outcomes[sim::OutcomeName(static_cast<sim::Outcome>(k))] = s.outcome_counts[k];
  }
  return {{"description", result.description},
          {"scenario_name", result.scenario_name},
          {"protocol", opt.eval.protocol},
          {"episodes", s.success.trials},
          {"successes", s.success.successes},
          {"success", s.success.rate},
          {"success_low", s.success.low},
          {"success_high", s.success.high},
          {"outcomes", outcomes},
          {"min_hunting_steps", s.min_hunting_steps},
          {"mean_hunting_steps", s.mean_hunting_steps},
          {"mean_steps_from_detection", s.mean_steps_from_detection},
          {"mean_reward_per_step", s.mean_reward_per_step},
          {"table", sim::FormatSummary(s)},
          {"notes", result.notes}};
}

int RunEval(const EvalOptions& opt) {
  if (!IsActorsFolder(opt.eval.method)) {
    return Fail("eval", absl::NotFoundError(absl::StrCat("--checkpoint: \"", opt.eval.method,
                                                         "\" is not a folder")));
  }
  if (opt.eval.protocol == "finetune") ReportBlas(true);
  sim::StepObserver observer;
  if (!opt.progress_file.empty()) observer = ProgressFile(opt.progress_file, opt.eval.episodes);
  auto result = EvaluateMethod(opt.eval, observer);
  if (!result.ok()) return Fail("eval", result.status());
  if (!opt.summary_json.empty()) {
    auto s = WriteFileAtomically(opt.summary_json, SummaryJson(opt, *result).dump(2) + "\n");
    if (!s.ok())
      return Fail("eval", absl::Status(s.code(), absl::StrCat("--summary-json: ", s.message())));
  }
  for (const auto& note : result->notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  std::printf("checkpoint %s, scenario %s, protocol %s\n", result->description.c_str(),
              result->scenario_name.c_str(), opt.eval.protocol.c_str());
  std::printf("%s", sim::FormatSummary(sim::Summarize(result->episodes)).c_str());
  if (!opt.eval.trajectory_out.empty()) {
    std::fprintf(stderr, "trajectory of episode %d written to %s\n", opt.eval.trajectory_episode,
                 opt.eval.trajectory_out.c_str());
  }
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
                   "(episode e on layout e mod COUNT); default test-a, the paper's test "
                   "scenario, where run and train default to training, the scenario runs train "
                   "on")
      ->capture_default_str();
  eval->add_option("--episodes", e->eval.episodes, "episodes")->capture_default_str();
  eval->add_option("--protocol", e->eval.protocol,
                   "frozen (deterministic, no learning) | finetune (keep learning, "
                   "docs/model.md#evaluation-protocols; a DAgger checkpoint keeps imitating its "
                   "expert, which labels the test episodes)")
      ->capture_default_str();
  eval->add_option("--server", e->eval.server, "evaluate in remote worlds ADDR[,ADDR]");
  AddServerSecurityFlags(eval, &e->eval.security);
  eval->add_option("--envs", e->eval.envs, "episodes stepped together")->capture_default_str();
  eval->add_option("--threads", e->eval.threads, "threads stepping the batch")
      ->capture_default_str();
  AddBackendFlag(eval, &e->eval.backend);
  e->eval.episode.Register(eval, sim::EpisodeConfig{},
                           "default: the checkpoint's own (paper for one that records none), "
                           "so a team is scored on what it trained on");
  eval->add_option("--progress-file", e->progress_file,
                   "a file rewritten with the episodes done while it runs (JSON; frozen: as "
                   "episodes end, finetune: at the end)");
  eval->add_option("--trajectory-out", e->eval.trajectory_out,
                   "write one frozen episode's trajectory here (for `auvhunt view` and `plot`)");
  eval->add_option("--trajectory-episode", e->eval.trajectory_episode,
                   "which episode --trajectory-out records")
      ->capture_default_str();
  eval->add_option("--summary-json", e->summary_json,
                   "also write the summary as JSON (success with its interval, outcome counts, "
                   "hunting steps, the table)");
  eval->callback([=]() { *exit_code = RunEval(*e); });
}

}  // namespace auvhunt::cli
