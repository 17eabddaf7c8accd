// `auvhunt run`: runs a policy for N episodes in-process and prints the
// summary table (and optionally one JSON object per episode).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/exported_actor.h"
#include "learner/predicting_env.h"
#include "learner/trainer.h"
#include "nlohmann/json.hpp"
#include "planning/planner_policy.h"
#include "remote/remote_batched_env.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"
#include "sim/trajectory.h"

namespace auvhunt::cli {
namespace {

struct RunOptions {
  std::string scenario = "training";
  std::string policy = "scripted";
  int episodes = 100;
  uint64_t seed = 0;
  bool json = false;
  std::string trajectory_out;
  int trajectory_episode = 0;
  int delay = 2;
  int update_period = 1;
  double loss = 0;        // packet loss probability per link
  int extra_latency = 0;  // random extra latency, 0..max steps
  std::string warmup = "true";
  std::string reward = "paper";
  bool jitter = false;
  std::string protocol;
  bool relative_bearing = false;
  int envs = 16;
  int threads = 1;
  bool quiet = false;
  std::string server;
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

// The planner hunters' configuration from the OMPL flags; the error names
// the flag.
absl::StatusOr<planning::PlannerPolicyConfig> PlannerConfigOf(const RunOptions& opt) {
  planning::PlannerPolicyConfig pc;
  auto type = planning::ParsePlannerType(opt.planner);
  if (!type.ok()) return absl::InvalidArgumentError("--" + std::string(type.status().message()));
  pc.planner = *type;
  auto budget = planning::ParsePlanBudget(opt.plan_budget);
  if (!budget.ok()) {
    return absl::InvalidArgumentError("--plan-" + std::string(budget.status().message()));
  }
  pc.plan_budget = *budget;
  pc.plan_iterations = opt.plan_iterations;
  pc.plan_budget_s = opt.plan_budget_ms / 1000.0;
  pc.replan_period = opt.replan_period;
  pc.relative_bearing = opt.relative_bearing;
  return pc;
}

// The planner hunters' plan counts, times and outcomes, below the summary.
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

int Run(RunOptions opt) {
  if (!opt.protocol.empty()) {
    if (opt.protocol != "frozen")
      return Fail("--protocol: only 'frozen' runs here (finetune needs a learner)");
    opt.jitter = true;
    opt.seed = 1000000;
  }
  auto layout = geometry::LoadScenario(opt.scenario);
  if (!layout.ok()) return Fail(std::string(layout.status().message()));
  auto world = geometry::World::Build(*layout);
  if (!world.ok()) return Fail(std::string(world.status().message()));

  sim::BatchConfig config;
  config.num_envs = std::max(1, std::min(opt.envs, opt.episodes));
  config.num_threads = std::max(0, opt.threads - 1);
  config.seed = opt.seed;
  config.keep_trajectories = opt.trajectory_out.empty() ? 0 : config.num_envs;
  config.episode.delay.latency = opt.delay;
  config.episode.delay.update_period = opt.update_period;
  config.episode.delay.loss_probability = opt.loss;
  config.episode.delay.extra_latency_max = opt.extra_latency;
  if (opt.warmup == "hold") {
    config.episode.delay.warmup = sim::Warmup::kHold;
  } else if (opt.warmup != "true") {
    return Fail("--warmup: must be 'true' or 'hold'");
  }
  config.episode.jitter = opt.jitter;
  config.episode.relative_bearing = opt.relative_bearing;
  if (auto s = sim::ParseRewardPreset(opt.reward, &config.episode.reward); !s.ok()) {
    return Fail(std::string(s.message()));
  }
  std::unique_ptr<sim::BatchedEnv> env;
  sim::LocalBatchedEnv* local = nullptr;
  remote::RemoteBatchedEnv* remote_env = nullptr;
  if (opt.server.empty()) {
    auto created = sim::LocalBatchedEnv::Create(*world, config);
    if (!created.ok()) return Fail(std::string(created.status().message()));
    local = created->get();
    env = std::move(*created);
  } else {
    remote::RemoteConfig rc;
    rc.servers = remote::SplitServers(opt.server);
    rc.layout_json = geometry::LayoutToJson(*layout);
    rc.batch = config;
    rc.streaming = opt.streaming;
    rc.keep_trajectories = std::max(8, config.num_envs);
    auto created = remote::RemoteBatchedEnv::Create(rc);
    if (!created.ok()) return Fail(std::string(created.status().message()));
    remote_env = created->get();
    env = std::move(*created);
  }

  std::unique_ptr<sim::Policy> policy;
  // Trained actors see their collaborators through the predictor they were
  // trained with.
  std::unique_ptr<learner::PredictingEnv> predicted;
  sim::BatchedEnv* target = env.get();
  planning::PlannerPolicy* planner = nullptr;
  if (opt.policy == "ompl") {
    // The static map is read locally, also when the episodes run on a server.
    auto pc = PlannerConfigOf(opt);
    if (!pc.ok()) return Fail(std::string(pc.status().message()));
    auto owned = std::make_unique<planning::PlannerPolicy>(env->spec(), **world,
                                                           config.episode.vehicle, *pc);
    planner = owned.get();
    policy = std::move(owned);
  } else if (opt.policy == "scripted") {
    sim::ScriptedPolicyConfig pc;
    pc.relative_bearing = opt.relative_bearing;
    policy = std::make_unique<sim::ScriptedPolicy>(env->spec(), layout->volume,
                                                   config.episode.vehicle, pc);
  } else if (opt.policy == "random") {
    policy = std::make_unique<sim::RandomPolicy>(env->spec(), opt.seed);
  } else if (opt.policy == "learned") {
    if (opt.checkpoint.empty()) return Fail("--policy learned needs --checkpoint DIR");
    auto ckpt = learner::LatestCheckpoint(opt.checkpoint);
    if (!ckpt.ok()) return Fail(std::string(ckpt.status().message()));
    auto actor = learner::ExportedActor::Load(*ckpt);
    if (!actor.ok()) return Fail(std::string(actor.status().message()));
    if (auto s = actor->CheckCompatible(env->spec()); !s.ok()) {
      return Fail(*ckpt + " is incompatible with this scenario: " + std::string(s.message()));
    }
    if (actor->info().predictor != "hold") {
      auto wrapped = learner::PredictingEnv::ForCheckpoint(
          env.get(), actor->info().predictor, *ckpt, layout->volume, opt.relative_bearing,
          config.episode.delay);
      if (!wrapped.ok()) return Fail(std::string(wrapped.status().message()));
      predicted = std::move(*wrapped);
      target = predicted.get();
    }
    policy = std::make_unique<learner::LearnedPolicy>(*std::move(actor));
  } else {
    return Fail("--policy: must be 'scripted', 'random', 'learned' or 'ompl'");
  }

  const auto start = std::chrono::steady_clock::now();
  auto last_print = start;
  int finished = 0, captures = 0;
  long long steps = 0;
  bool saved = false;
  auto observer = [&](const sim::BatchStep& step) {
    steps += env->num_envs();
    for (const auto& e : step.ended) {
      if (e.episode < opt.episodes) {
        ++finished;
        captures += e.outcome == sim::Outcome::kCapture;
      }
    }
    if (!opt.trajectory_out.empty() && !saved && local != nullptr) {
      for (const auto& rec : local->recorded()) {
        if (rec.summary.episode != opt.trajectory_episode) continue;
        auto s = sim::WriteTrajectoryFile(opt.trajectory_out, *layout, rec, config.episode.dt);
        if (!s.ok()) std::fprintf(stderr, "auvhunt run: %s\n", std::string(s.message()).c_str());
        saved = true;
      }
    }
    if (!opt.trajectory_out.empty() && !saved && remote_env != nullptr) {
      for (const auto& e : step.ended) {
        if (e.episode != opt.trajectory_episode) continue;
        auto json = remote_env->FetchTrajectory(e.episode);
        if (!json.ok()) {
          std::fprintf(stderr, "auvhunt run: %s\n", std::string(json.status().message()).c_str());
          continue;
        }
        std::FILE* f = std::fopen(opt.trajectory_out.c_str(), "w");
        if (f != nullptr) {
          std::fputs(json->c_str(), f);
          std::fclose(f);
          saved = true;
        }
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (!opt.quiet && now - last_print > std::chrono::seconds(2)) {
      last_print = now;
      const double secs = std::chrono::duration<double>(now - start).count();
      const double eta = finished > 0 ? secs * (opt.episodes - finished) / finished : 0.0;
      std::fprintf(stderr, "  %d/%d episodes, success %.1f %%, %.0f env-steps/s, ETA %.0f s\n",
                   finished, opt.episodes, finished ? 100.0 * captures / finished : 0.0,
                   steps / secs, eta);
    }
  };
  auto results = sim::RunEpisodes(target, policy.get(), opt.episodes, observer);
  if (!results.ok()) return Fail(std::string(results.status().message()));
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (opt.json) {
    for (const auto& e : *results) {
      nlohmann::json j = {{"episode", e.episode},
                          {"seed", e.seed},
                          {"outcome", sim::OutcomeName(e.outcome)},
                          {"steps", e.steps},
                          {"return", e.mean_return},
                          {"reward_per_step", e.mean_reward_per_step},
                          {"first_detection_step", e.first_detection_step}};
      std::printf("%s\n", j.dump().c_str());
    }
  } else {
    std::printf(
        "scenario %s, policy %s, reward %s, delay L=%d P=%d loss %g extra 0..%d, jitter %s, "
        "seed %llu\n",
        layout->name.c_str(), opt.policy.c_str(), opt.reward.c_str(), opt.delay, opt.update_period,
        opt.loss, opt.extra_latency, opt.jitter ? "on" : "off",
        static_cast<unsigned long long>(opt.seed));
    std::printf("%s", sim::FormatSummary(sim::Summarize(*results)).c_str());
    std::printf("wall time           %.1f s (%.0f env-steps/s)\n", secs, steps / secs);
    if (planner != nullptr) PrintPlanStats(planner->stats(), opt);
  }
  if (!opt.trajectory_out.empty()) {
    if (saved) {
      std::fprintf(stderr, "trajectory of episode %d written to %s\n", opt.trajectory_episode,
                   opt.trajectory_out.c_str());
    } else {
      std::fprintf(stderr, "auvhunt run: episode %d was not recorded\n", opt.trajectory_episode);
      return 1;
    }
  }
  return 0;
}

}  // namespace

void AddRunCommand(CLI::App* app, int* exit_code) {
  auto opt = std::make_shared<RunOptions>();
  auto* run = app->add_subcommand("run", "Run a policy for N episodes and print the summary");
  run->add_option("--scenario", opt->scenario, "scenario name or layout file")
      ->capture_default_str();
  run->add_option("--policy", opt->policy, "scripted | random | learned | ompl")
      ->capture_default_str();
  run->add_option("--planner", opt->planner, "with --policy ompl: rrtconnect | rrtstar")
      ->capture_default_str();
  run->add_option("--plan-budget", opt->plan_budget,
                  "with --policy ompl: what bounds a plan: iterations (repeats on any machine) | "
                  "wall (wall-clock time, --plan-budget-ms)")
      ->capture_default_str();
  run->add_option("--plan-iterations", opt->plan_iterations,
                  "with --policy ompl --plan-budget iterations: planner iterations per plan, "
                  "0 = the planner's default (rrtconnect 5000, rrtstar 400)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  run->add_option("--plan-budget-ms", opt->plan_budget_ms,
                  "with --policy ompl --plan-budget wall: time per plan")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 10000.0));
  run->add_option("--replan-period", opt->replan_period,
                  "with --policy ompl: steps between plans while following a path")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  run->add_option("--checkpoint", opt->checkpoint,
                  "with --policy learned: run or checkpoint folder");
  run->add_option("--episodes", opt->episodes, "number of episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  run->add_option("--seed", opt->seed, "episode e uses seed + e")->capture_default_str();
  run->add_flag("--json", opt->json, "print one JSON object per episode instead of the table");
  run->add_option("--trajectory-out", opt->trajectory_out, "write one episode's trajectory here");
  run->add_option("--trajectory-episode", opt->trajectory_episode,
                  "which episode --trajectory-out records")
      ->capture_default_str();
  run->add_option("--delay", opt->delay, "acoustic latency L in steps")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  run->add_option("--update-period", opt->update_period, "collaborator update period in steps")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  run->add_option("--warmup", opt->warmup, "before the first packet: true | hold")
      ->capture_default_str();
  run->add_option("--loss", opt->loss, "acoustic packet loss probability per link, [0, 1)")
      ->capture_default_str();
  run->add_option("--extra-latency", opt->extra_latency,
                  "random extra latency per packet, uniform 0..N steps")
      ->capture_default_str();
  run->add_option("--reward", opt->reward, "paper | shaped")->capture_default_str();
  run->add_flag("--jitter", opt->jitter, "start jitter (SPEC §5)");
  run->add_option("--protocol", opt->protocol, "frozen = jitter on, seeds 1000000 + e (SPEC §5)");
  run->add_flag("--relative-bearing", opt->relative_bearing, "observation variant phi - psi");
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
  run->callback([=]() { *exit_code = Run(*opt); });
}

}  // namespace auvhunt::cli
