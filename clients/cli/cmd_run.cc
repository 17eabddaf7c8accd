// `auvhunt run`: runs a policy for N episodes in-process or in remote worlds
// and prints the summary table (and optionally one JSON object per episode).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/method_eval.h"
#include "clients/cli/methods.h"
#include "clients/cli/policy_flags.h"
#include "clients/cli/server_flags.h"
#include "clients/cli/trajectory_saver.h"
#include "common/status_macros.h"
#include "geometry/reach_ratio.h"
#include "nlohmann/json.hpp"
#include "planning/planner_policy.h"
#include "sim/evaluation.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

struct RunOptions {
  std::string scenario = "training";
  std::string policy = "scripted-v2";  // the best hunters (RESULTS.md)
  int episodes = 100;
  uint64_t seed = 0;
  bool json = false;
  std::string trajectory_out;
  int trajectory_episode = 0;
  std::string backend = "auto";
  EpisodeFlags episode;
  bool jitter = false;
  // "frozen" or "none"; "" = frozen, unless --seed or --jitter is given.
  std::string protocol;
  bool seed_given = false, jitter_given = false;
  int envs = 16;
  int threads = 1;
  bool quiet = false;
  std::string server;
  wire::ClientSecurity security;
  bool streaming = false;
  std::string checkpoint;
  std::string planner = "rrtconnect";
  std::string plan_budget = "iterations";
  int plan_iterations = 0;  // 0 = the planner's default
  double plan_budget_ms = 10.0;
  int replan_period = 10;
};

int Fail(const std::string& message) {
  std::fprintf(stderr, "auvhunt run: %s\n", message.c_str());
  return 2;
}

// The policy `opt` names, for the episodes of `stack`; `*planner` is set for
// the OMPL hunters.
absl::StatusOr<std::unique_ptr<sim::Policy>> RunPolicy(const RunOptions& opt, const EnvStack& stack,
                                                       const std::optional<LoadedActors>& actors,
                                                       planning::PlannerPolicy** planner) {
  MethodOptions mo;
  auto kind = MethodOfKinds(opt.policy, {MethodKind::kPlanner}, "--policy");
  if (kind.ok()) {
    ASSIGN_OR_RETURN(mo.planner.planner, planning::ParsePlannerType(opt.planner));
    auto budget = planning::ParsePlanBudget(opt.plan_budget);
    if (!budget.ok()) {
      return absl::InvalidArgumentError("--plan-" + std::string(budget.status().message()));
    }
    mo.planner.plan_budget = *budget;
    mo.planner.plan_iterations = opt.plan_iterations;
    mo.planner.plan_budget_s = opt.plan_budget_ms / 1000.0;
    mo.planner.replan_period = opt.replan_period;
  }
  mo.seed = opt.seed;
  if (actors) mo.actors = &*actors;
  return MakePolicy(opt.policy, stack, mo, planner);
}

// Counts finished episodes, prints the progress line and saves the one
// trajectory asked for.
class RunObserver {
 public:
  RunObserver(const RunOptions& opt, const EnvStack& stack) : opt_(opt), stack_(stack) {}
  void operator()(const sim::BatchStep& step) {
    steps_ += stack_.batch->num_envs();
    for (const auto& e : step.ended) {
      if (e.episode >= opt_.episodes) continue;
      ++finished_;
      captures_ += e.outcome == sim::Outcome::kCapture;
    }
    if (!opt_.trajectory_out.empty()) saver_(step);
    const auto now = std::chrono::steady_clock::now();
    if (opt_.quiet || now - last_print_ <= std::chrono::seconds(2)) return;
    last_print_ = now;
    const double secs = seconds();
    const double eta = finished_ > 0 ? secs * (opt_.episodes - finished_) / finished_ : 0.0;
    std::fprintf(stderr, "  %d/%d episodes, success %.1f %%, %.0f env-steps/s, ETA %.0f s\n",
                 finished_, opt_.episodes, finished_ ? 100.0 * captures_ / finished_ : 0.0,
                 steps_ / secs, eta);
  }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  long long steps() const { return steps_; }
  const TrajectorySaver& saver() const { return saver_; }

 private:
  const RunOptions& opt_;
  const EnvStack& stack_;
  TrajectorySaver saver_{stack_, opt_.trajectory_episode, opt_.trajectory_out};
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_print_ = start_;
  int finished_ = 0, captures_ = 0;
  long long steps_ = 0;
};

void PrintPlanStats(const planning::PlanStats& ps, const RunOptions& opt) {
  const auto per = [](double total, int64_t n) { return n > 0 ? 1e3 * total / n : 0.0; };
  const auto type = planning::ParsePlannerType(opt.planner);
  const int iterations = opt.plan_iterations > 0 || !type.ok()
                             ? opt.plan_iterations
                             : planning::DefaultPlanIterations(*type);
  const std::string budget = opt.plan_budget == "wall"
                                 ? absl::StrFormat("budget %.1f ms", opt.plan_budget_ms)
                                 : absl::StrFormat("budget %d iterations", iterations);
  std::printf("plans               %lld (%lld ran OMPL, %lld errors), %s, %s\n",
              static_cast<long long>(ps.plans), static_cast<long long>(ps.ompl_plans),
              static_cast<long long>(ps.errors), opt.planner.c_str(), budget.c_str());
  std::printf("plan time           mean %.3f ms, OMPL mean %.3f ms, max %.1f ms\n",
              per(ps.plan_time_s, ps.plans), per(ps.ompl_time_s, ps.ompl_plans),
              1e3 * ps.max_plan_time_s);
  std::printf("plan iterations     OMPL mean %.1f, max %lld\n",
              ps.ompl_plans > 0 ? static_cast<double>(ps.ompl_iterations) / ps.ompl_plans : 0.0,
              static_cast<long long>(ps.max_plan_iterations));
  std::printf(
      "plan outcomes       exact %lld, approximate %lld, timeout %lld, "
      "invalid start %lld, invalid goal %lld\n",
      static_cast<long long>(ps.outcomes[0]), static_cast<long long>(ps.outcomes[1]),
      static_cast<long long>(ps.outcomes[2]), static_cast<long long>(ps.outcomes[3]),
      static_cast<long long>(ps.outcomes[4]));
}

void PrintResults(const RunOptions& opt, const EnvStack& stack,
                  const std::vector<sim::EpisodeSummary>& results, const RunObserver& observer) {
  if (opt.json) {
    std::vector<double> reach;  // per layout of the set
    for (const auto& layout : stack.layouts)
      reach.push_back(geometry::ComputeReachRatio(layout).ratio);
    for (const auto& e : results) {
      const size_t layout = static_cast<size_t>(e.episode) % stack.layouts.size();
      nlohmann::json j = {{"episode", e.episode},
                          {"layout", stack.layouts[layout].name},
                          {"reach_ratio", reach[layout]},
                          {"seed", e.seed},
                          {"outcome", sim::OutcomeName(e.outcome)},
                          {"steps", e.steps},
                          {"return", e.mean_return},
                          {"reward_per_step", e.mean_reward_per_step},
                          {"first_detection_step", e.first_detection_step}};
      std::printf("%s\n", j.dump().c_str());
    }
    return;
  }
  const sim::EpisodeConfig& ep = stack.batch->spec().episode;
  std::printf(
      "scenario %s, policy %s, reward %s, delay L=%d P=%d loss %g extra 0..%d, jitter %s, "
      "seed %llu\n",
      stack.scenario_name.c_str(), opt.policy.c_str(), sim::RewardPresetName(ep.reward),
      ep.delay.latency, ep.delay.update_period, ep.delay.loss_probability,
      ep.delay.extra_latency_max, ep.jitter ? "on" : "off",
      static_cast<unsigned long long>(opt.protocol == "frozen" ? sim::kFrozenSeed : opt.seed));
  std::printf("%s", sim::FormatSummary(sim::Summarize(results)).c_str());
  const bool repeated =
      !ep.jitter && results.size() > 1 &&
      std::all_of(results.begin(), results.end(), [&](const sim::EpisodeSummary& e) {
        return e.outcome == results[0].outcome && e.steps == results[0].steps &&
               e.mean_return == results[0].mean_return;
      });
  if (repeated) {
    std::printf(
        "note: start jitter is off, and the %zu episodes are one episode repeated: the interval "
        "above counts them as independent (--protocol frozen varies the starts)\n",
        results.size());
  }
  const double secs = observer.seconds();
  std::printf("wall time           %.1f s (%.0f env-steps/s)\n", secs, observer.steps() / secs);
}

// The protocol `opt` runs: as given, else frozen unless --seed or --jitter
// chose the episodes; INVALID_ARGUMENT naming the flag otherwise.
absl::StatusOr<std::string> ResolveProtocol(const RunOptions& opt) {
  if (opt.protocol.empty()) return opt.seed_given || opt.jitter_given ? "none" : "frozen";
  if (opt.protocol == "none") return opt.protocol;
  if (opt.protocol != "frozen") {
    return absl::InvalidArgumentError(
        "--protocol: frozen (the default) or none here (finetune needs a learner: auvhunt eval "
        "--protocol finetune)");
  }
  if (opt.seed_given || opt.jitter_given) {
    return absl::InvalidArgumentError(
        absl::StrCat(opt.seed_given ? "--seed" : "--jitter",
                     ": the frozen protocol sets the seeds (1000000 + e) and the start jitter; "
                     "--protocol none to set them"));
  }
  return opt.protocol;
}

int Run(RunOptions opt) {
  auto protocol = ResolveProtocol(opt);
  if (!protocol.ok()) return Fail(std::string(protocol.status().message()));
  opt.protocol = *protocol;
  StackConfig sc;
  sc.scenario = opt.scenario;
  sc.server = opt.server;
  sc.security = opt.security;
  sc.streaming = opt.streaming;
  sc.backend = opt.backend;
  sc.batch.num_envs = std::max(1, std::min(opt.envs, opt.episodes));
  sc.batch.num_threads = std::max(0, opt.threads - 1);
  sc.batch.seed = opt.seed;
  if (!opt.trajectory_out.empty()) {
    sc.batch.keep_trajectories = LocalTrajectoriesToKeep(sc.batch.num_envs);
    sc.remote_keep_trajectories = RemoteTrajectoriesToKeep(sc.batch.num_envs);
  }
  std::optional<LoadedActors> actors;
  if (opt.policy == "learned") {
    if (opt.checkpoint.empty()) return Fail("--policy learned needs --checkpoint DIR");
    auto loaded = LoadActors(opt.checkpoint, opt.episode);
    if (!loaded.ok()) return Fail(std::string(loaded.status().message()));
    actors = *std::move(loaded);
    for (const auto& note : actors->notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    sc.batch.episode = actors->episode;
    // Trained actors see their collaborators through the predictor they were
    // trained with.
    sc.predictor = actors->actor.info().predictor;
    sc.predictor_checkpoint = actors->checkpoint;
    sc.residual_base = actors->actor.info().residual_base;
    sc.residual_scale = actors->actor.info().residual_scale;
  } else if (auto s = opt.episode.Apply(&sc.batch.episode); !s.ok()) {
    return Fail(std::string(s.message()));
  }
  sc.batch.episode.jitter = opt.jitter;
  if (opt.protocol == "frozen") {
    if (auto s = ApplyProtocol(opt.protocol, &sc.batch); !s.ok()) {
      return Fail(std::string(s.message()));
    }
  }
  auto stack = BuildEnvStack(sc);
  if (!stack.ok()) return Fail(std::string(stack.status().message()));
  planning::PlannerPolicy* planner = nullptr;
  auto policy = RunPolicy(opt, **stack, actors, &planner);
  if (!policy.ok()) return Fail(std::string(policy.status().message()));
  RunObserver observer(opt, **stack);
  auto results = sim::RunEpisodes((*stack)->env(), policy->get(), opt.episodes,
                                  [&](const sim::BatchStep& s) { observer(s); });
  if (!results.ok()) return Fail(std::string(results.status().message()));
  PrintResults(opt, **stack, *results, observer);
  if (planner != nullptr && !opt.json) PrintPlanStats(planner->stats(), opt);
  if (opt.trajectory_out.empty()) return 0;
  if (!observer.saver().saved()) {
    if (!observer.saver().status().ok())
      return Fail(std::string(observer.saver().status().message()));
    std::fprintf(stderr, "auvhunt run: episode %d was not recorded\n", opt.trajectory_episode);
    return 1;
  }
  std::fprintf(stderr, "trajectory of episode %d written to %s\n", opt.trajectory_episode,
               opt.trajectory_out.c_str());
  return 0;
}

}  // namespace

void AddRunCommand(CLI::App* app, int* exit_code) {
  auto opt = std::make_shared<RunOptions>();
  auto* run = app->add_subcommand("run", "Run a policy for N episodes and print the summary");
  run->add_option("--scenario", opt->scenario,
                  "scenario name or layout file, or a set: gen:SEED:COUNT or a folder of layouts "
                  "(episode e on layout e mod COUNT)")
      ->capture_default_str();
  ReadsEarlierPolicyNames(run->add_option("--policy", opt->policy,
                                          MethodHelp({MethodKind::kScripted, MethodKind::kPlanner,
                                                      MethodKind::kRandom, MethodKind::kLearned})))
      ->capture_default_str();
  run->add_option("--planner", opt->planner, "with --policy ompl-v2|ompl-v1: rrtconnect | rrtstar")
      ->capture_default_str();
  run->add_option(
         "--plan-budget", opt->plan_budget,
         "with --policy ompl-v2|ompl-v1: what bounds a plan: iterations (repeats on any machine) | "
         "wall (wall-clock time, --plan-budget-ms)")
      ->capture_default_str();
  run->add_option(
         "--plan-iterations", opt->plan_iterations,
         "with --policy ompl-v2|ompl-v1 --plan-budget iterations: planner iterations per plan, "
         "0 = the planner's default (rrtconnect 5000, rrtstar 400)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  run->add_option("--plan-budget-ms", opt->plan_budget_ms,
                  "with --policy ompl-v2|ompl-v1 --plan-budget wall: time per plan")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 10000.0));
  run->add_option("--replan-period", opt->replan_period,
                  "with --policy ompl-v2|ompl-v1: steps between plans while following a path")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  run->add_option("--checkpoint", opt->checkpoint,
                  "with --policy learned: run or checkpoint folder (its delay, channel, reward "
                  "and observation variant are adopted; flags given override them)");
  run->add_option("--episodes", opt->episodes, "number of episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  auto* seed = run->add_option("--seed", opt->seed,
                               "episode e uses seed + e (with --protocol none, which it implies)")
                   ->capture_default_str();
  run->add_flag("--json", opt->json, "print one JSON object per episode instead of the table");
  run->add_option("--trajectory-out", opt->trajectory_out, "write one episode's trajectory here");
  AddBackendFlag(run, &opt->backend);
  run->add_option("--trajectory-episode", opt->trajectory_episode,
                  "which episode --trajectory-out records")
      ->capture_default_str();
  opt->episode.Register(run, sim::EpisodeConfig{},
                        "default paper, the paper's terms as written, as compare scores the "
                        "hand-written hunters (trained actors keep their own, here, in eval and "
                        "in compare; train defaults to shaped, a learning aid)");
  auto* jitter = run->add_flag(
      "--jitter", opt->jitter,
      "start jitter (with --protocol none, which it implies; docs/model.md#evaluation-protocols)");
  run->add_option("--protocol", opt->protocol,
                  "frozen (default: jitter on, seeds 1000000 + e, as eval and compare) | none "
                  "(--seed and --jitter as given; docs/model.md#evaluation-protocols)");
  run->add_option("--envs", opt->envs, "episodes stepped together")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  run->add_option("--threads", opt->threads, "threads stepping the batch")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  run->add_flag("-q,--quiet", opt->quiet, "no progress lines");
  run->add_option("--server", opt->server,
                  "run in worlds hosted by auvhunt-world servers: ADDR[,ADDR...]");
  run->add_flag("--streaming", opt->streaming, "with --server: step through StepStream");
  AddServerSecurityFlags(run, &opt->security);
  run->callback([=]() {
    opt->seed_given = seed->count() > 0;
    opt->jitter_given = jitter->count() > 0;
    *exit_code = Run(*opt);
  });
}

}  // namespace auvhunt::cli
