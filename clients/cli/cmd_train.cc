// `auvhunt train` and `auvhunt eval`: SAC hunters trained and evaluated on
// in-process or remote worlds.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/cpu_threads.h"
#include "learner/exported_actor.h"
#include "learner/group_predictor.h"
#include "learner/group_state.h"
#include "learner/predicting_env.h"
#include "learner/trainer.h"
#include "nlohmann/json.hpp"
#include "remote/remote_batched_env.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"

namespace auvhunt::cli {
namespace {

struct TrainOptions {
  std::string algo = "sac";
  std::string scenario = "training";
  int episodes = 0;  // 0 = the preset's
  std::string out;
  bool resume = false;
  std::string preset = "cpu-budget";
  std::string server;
  std::string reward = "shaped";
  uint64_t seed = 1;
  int envs = 0;  // 0 = the preset's
  std::string critic = "paper";
  std::string networks = "shared";
  int hidden = 0;
  double max_minutes = 0;
  int delay = 2;
  int update_period = 1;
  double loss = 0;        // packet loss probability per link
  int extra_latency = 0;  // random extra latency, 0..max steps
  int eval_every = 100;
  int eval_episodes = 20;
  double updates_per_step = 0;  // 0 = the preset's
  bool relative_bearing = false;
  std::string predictor = "hold";
  double lr = 0;             // 0 = the preset's (3e-4)
  int batch_size = 0;        // 0 = the preset's
  int warmup = -1;           // -1 = the preset's
  double initial_alpha = 0;  // 0 = SacConfig's (1.0)
  bool quiet = false;
};

int Fail(const std::string& what, const std::string& message) {
  std::fprintf(stderr, "auvhunt %s: %s\n", what.c_str(), message.c_str());
  return 2;
}

// Creates an in-process or remote batch.
absl::StatusOr<std::unique_ptr<sim::BatchedEnv>> MakeEnv(const std::string& server,
                                                         const geometry::Layout& layout,
                                                         const sim::BatchConfig& config) {
  if (server.empty()) {
    auto world = geometry::World::Build(layout);
    if (!world.ok()) return world.status();
    auto env = sim::LocalBatchedEnv::Create(*world, config);
    if (!env.ok()) return env.status();
    return std::unique_ptr<sim::BatchedEnv>(std::move(*env));
  }
  remote::RemoteConfig rc;
  rc.servers = remote::SplitServers(server);
  rc.layout_json = geometry::LayoutToJson(layout);
  rc.batch = config;
  rc.keep_trajectories = 0;
  auto env = remote::RemoteBatchedEnv::Create(rc);
  if (!env.ok()) return env.status();
  return std::unique_ptr<sim::BatchedEnv>(std::move(*env));
}

void ReportBlas(bool quiet) {
  learner::ApplyThreadPolicy(learner::ThreadPolicy{});
  const learner::BlasReport blas = learner::CheckBlas();
  if (blas.slow) {
    std::fprintf(stderr,
                 "WARNING: a 256^3 sgemm ran at %.1f GFLOP/s (< 50) with %s; training will be "
                 "slow. Either the CPU is busy or this is not OpenBLAS (scripts/setup.sh installs "
                 "libopenblas0-pthread).\n",
                 blas.gflops, blas.library.c_str());
  } else if (!quiet) {
    std::fprintf(stderr, "BLAS: %s, 256^3 sgemm %.1f GFLOP/s\n", blas.library.c_str(), blas.gflops);
  }
}

int RunTrain(const TrainOptions& opt) {
  if (opt.algo != "sac" && opt.algo != "sac-oracle" && opt.algo != "s4ac") {
    return Fail("train", "--algo: must be 'sac', 'sac-oracle' or 's4ac' (maddpg is not built yet)");
  }
  std::string predictor = opt.predictor;
  if (opt.algo == "s4ac") {
    if (predictor != "hold" && predictor != "ssig") {
      return Fail("train", "--predictor: s4ac is SAC with the ssig predictor");
    }
    predictor = "ssig";
  }
  auto layout = geometry::LoadScenario(opt.scenario);
  if (!layout.ok()) return Fail("train", std::string(layout.status().message()));

  learner::TrainConfig tc;
  tc.algorithm = opt.algo;
  tc.scenario = layout->name;
  tc.out_dir = opt.out;
  tc.resume = opt.resume;
  tc.seed = opt.seed;
  tc.progress = !opt.quiet;
  tc.max_wall_s = opt.max_minutes * 60;
  tc.eval_every = opt.eval_every;
  tc.eval_episodes = opt.eval_episodes;
  int envs = 8;
  if (opt.preset == "paper") {
    // Paper Table 1: one environment, an update per transition, replay 2048.
    tc.episodes = 6000;
    tc.warmup_steps = 1000;
    tc.updates_per_step = 1.0;
    tc.replay_capacity = 2048;
    tc.sac.hidden = 256;
    tc.sac.batch_size = 256;
    envs = 1;
  } else if (opt.preset == "cpu-budget") {
    // Sized by measurement for <= 75 min on 2 cores (BENCHMARKS.md).
    tc.episodes = 1500;
    tc.warmup_steps = 10000;
    tc.updates_per_step = 0.5;
    tc.replay_capacity = 300000;
    tc.sac.hidden = 128;
    if (tc.max_wall_s == 0) tc.max_wall_s = 75 * 60;
    tc.sac.batch_size = 256;
    envs = 8;
  } else {
    return Fail("train", "--preset: must be 'cpu-budget' or 'paper'");
  }
  if (opt.episodes > 0) tc.episodes = opt.episodes;
  if (opt.envs > 0) envs = opt.envs;
  if (opt.hidden > 0) tc.sac.hidden = opt.hidden;
  if (opt.updates_per_step > 0) tc.updates_per_step = opt.updates_per_step;
  if (opt.warmup >= 0) tc.warmup_steps = opt.warmup;
  if (opt.lr > 0) tc.sac.actor_lr = tc.sac.critic_lr = tc.sac.alpha_lr = opt.lr;
  if (opt.batch_size > 0) tc.sac.batch_size = opt.batch_size;
  if (opt.initial_alpha > 0) tc.sac.initial_alpha = opt.initial_alpha;
  if (auto s = learner::ParseCriticInput(opt.critic, &tc.sac.critic); !s.ok()) {
    return Fail("train", std::string(s.message()));
  }
  if (auto s = learner::ParseNetworkLayout(opt.networks, &tc.sac.layout); !s.ok()) {
    return Fail("train", std::string(s.message()));
  }
  sim::BatchConfig bc;
  bc.num_envs = envs;
  bc.seed = opt.seed * 1000003;
  bc.global_state = true;
  bc.episode.delay.latency = opt.algo == "sac-oracle" ? 0 : opt.delay;
  bc.episode.delay.update_period = opt.algo == "sac-oracle" ? 1 : opt.update_period;
  bc.episode.delay.loss_probability = opt.algo == "sac-oracle" ? 0.0 : opt.loss;
  bc.episode.delay.extra_latency_max = opt.algo == "sac-oracle" ? 0 : opt.extra_latency;
  bc.episode.jitter = true;
  bc.episode.relative_bearing = opt.relative_bearing;
  if (auto s = sim::ParseRewardPreset(opt.reward, &bc.episode.reward); !s.ok()) {
    return Fail("train", std::string(s.message()));
  }
  tc.episode = bc.episode;
  if (opt.resume) {
    auto next = learner::CheckpointNextEpisode(opt.out);
    if (next.ok()) bc.seed += *next;
  }
  auto env = MakeEnv(opt.server, *layout, bc);
  if (!env.ok()) return Fail("train", std::string(env.status().message()));
  tc.predictor = predictor;
  learner::GroupPredictorUse learned;
  if (learner::PredictingEnv::IsLearned(predictor)) {
    learner::GroupPredictorConfig gc;
    gc.kind = predictor;
    gc.state_dim = learner::kGroupNumbersPerHunter * (*env)->spec().num_hunters;
    gc.seed = opt.seed;
    auto model = learner::GroupPredictor::Create(gc);
    if (!model.ok()) return Fail("train", std::string(model.status().message()));
    learned.model = std::move(*model);
    tc.group_predictor = learned.model;
  }
  std::unique_ptr<learner::PredictingEnv> predicted;
  sim::BatchedEnv* train_env = env->get();
  if (predictor != "hold") {
    auto wrapped =
        learner::PredictingEnv::Create(env->get(), predictor, layout->volume,
                                       bc.episode.relative_bearing, bc.episode.delay, learned);
    if (!wrapped.ok()) return Fail("train", std::string(wrapped.status().message()));
    predicted = std::move(*wrapped);
    train_env = predicted.get();
  }
  sim::BatchConfig ec = bc;
  ec.num_envs = std::min(10, std::max(1, opt.eval_episodes));
  ec.seed = 1000000;
  auto eval_env = MakeEnv("", *layout, ec);
  if (!eval_env.ok()) return Fail("train", std::string(eval_env.status().message()));
  std::unique_ptr<learner::PredictingEnv> eval_predicted;
  sim::BatchedEnv* eval_target = eval_env->get();
  if (predictor != "hold") {
    learner::GroupPredictorUse frozen = learned;
    frozen.learn = false;  // evaluations use the model as it is, without feeding it
    eval_predicted =
        *learner::PredictingEnv::Create(eval_env->get(), predictor, layout->volume,
                                        bc.episode.relative_bearing, bc.episode.delay, frozen);
    eval_target = eval_predicted.get();
  }

  ReportBlas(opt.quiet);
  std::fprintf(stderr,
               "training %s on %s: %d episodes, %d envs, preset %s, reward %s, delay L=%d "
               "(loss %g, extra latency 0..%d), predictor %s, critic %s, networks %s, hidden %d "
               "-> %s\n",
               opt.algo.c_str(), layout->name.c_str(), tc.episodes, envs, opt.preset.c_str(),
               opt.reward.c_str(), bc.episode.delay.latency, bc.episode.delay.loss_probability,
               bc.episode.delay.extra_latency_max, predictor.c_str(), opt.critic.c_str(),
               opt.networks.c_str(), tc.sac.hidden, opt.out.c_str());
  auto result = learner::Train(train_env, eval_target, tc);
  if (!result.ok()) return Fail("train", std::string(result.status().message()));
  std::printf("episodes            %d%s\n", result->episodes,
              result->finished ? "" : " (stopped by --max-minutes; resume with --resume)");
  std::printf("transitions         %lld\n", static_cast<long long>(result->env_steps));
  std::printf("updates             %lld\n", static_cast<long long>(result->updates));
  std::printf("first success       %s\n",
              result->first_success_episode < 0
                  ? "none"
                  : absl::StrFormat("episode %d", result->first_success_episode).c_str());
  std::printf(
      "training success    %.1f %% (95%% CI %.1f–%.1f %%) over this session's %d episodes\n",
      100 * result->success.rate, 100 * result->success.low, 100 * result->success.high,
      result->success.trials);
  std::printf("wall time           %.1f min (all sessions %.1f min)\n", result->wall_s / 60,
              result->total_wall_s / 60);
  if (predicted != nullptr) {
    std::printf(
        "predictor error     %.2f m (mean collaborator position error the policy saw, "
        "age >= 1, %lld estimates)\n",
        predicted->stats().mean_position_error(),
        static_cast<long long>(predicted->stats().position_error_count));
  }
  if (learned.model != nullptr) {
    const learner::PredictionStats& ps = predicted->stats();
    std::printf(
        "predictor %-9s %lld predictions, %.1f %% accepted, %lld training pairs, %lld "
        "minibatches\n",
        predictor.c_str(), static_cast<long long>(ps.predictions), 100 * ps.acceptance(),
        static_cast<long long>(ps.pairs_added),
        static_cast<long long>(learned.model->num_train_steps()));
  }
  return 0;
}

struct EvalOptions {
  std::string checkpoint;
  std::string scenario = "test-a";
  int episodes = 1000;
  std::string protocol = "frozen";
  std::string server;
  int envs = 16;
  int threads = 1;
  double loss = -1;        // −1 = as trained
  int extra_latency = -1;  // −1 = as trained
  bool json = false;
};

int RunEval(const EvalOptions& opt) {
  auto ckpt = learner::LatestCheckpoint(opt.checkpoint);
  if (!ckpt.ok()) return Fail("eval", std::string(ckpt.status().message()));
  auto actor = learner::ExportedActor::Load(*ckpt);
  if (!actor.ok()) return Fail("eval", std::string(actor.status().message()));
  auto layout = geometry::LoadScenario(opt.scenario);
  if (!layout.ok()) return Fail("eval", std::string(layout.status().message()));
  const learner::ActorInfo& info = actor->info();
  sim::BatchConfig bc;
  bc.num_envs = std::max(1, std::min(opt.envs, opt.episodes));
  bc.num_threads = std::max(0, opt.threads - 1);
  bc.episode.delay.latency = info.latency;
  bc.episode.delay.update_period = info.update_period;
  bc.episode.delay.loss_probability = opt.loss >= 0 ? opt.loss : info.loss_probability;
  bc.episode.delay.extra_latency_max =
      opt.extra_latency >= 0 ? opt.extra_latency : info.extra_latency_max;
  bc.episode.relative_bearing = info.relative_bearing;
  if (auto s = sim::ParseRewardPreset(info.reward, &bc.episode.reward); !s.ok()) {
    return Fail("eval", std::string(s.message()));
  }
  bc.episode.jitter = true;
  bc.seed = 1000000;
  auto env = MakeEnv(opt.server, *layout, bc);
  if (!env.ok()) return Fail("eval", std::string(env.status().message()));
  if (auto s = actor->CheckCompatible((*env)->spec()); !s.ok()) {
    return Fail("eval", absl::StrFormat("%s is incompatible with %s: %s", *ckpt, opt.scenario,
                                        s.message()));
  }
  std::unique_ptr<learner::PredictingEnv> predicted;
  sim::BatchedEnv* target = env->get();
  if (info.predictor != "hold") {
    // A learned predictor keeps learning only under the finetune protocol.
    auto wrapped = learner::PredictingEnv::ForCheckpoint(
        env->get(), info.predictor, *ckpt, layout->volume, info.relative_bearing, bc.episode.delay,
        /*learn=*/opt.protocol == "finetune");
    if (!wrapped.ok()) return Fail("eval", std::string(wrapped.status().message()));
    predicted = std::move(*wrapped);
    target = predicted.get();
  }
  std::vector<sim::EpisodeSummary> episodes;
  if (opt.protocol == "frozen") {
    learner::LearnedPolicy policy(*actor);
    auto results = sim::RunEpisodes(target, &policy, opt.episodes);
    if (!results.ok()) return Fail("eval", std::string(results.status().message()));
    episodes = *results;
  } else if (opt.protocol == "finetune") {
    ReportBlas(true);
    learner::TrainConfig tc;
    std::ifstream state(*ckpt + "/state.json");
    nlohmann::json j;
    state >> j;
    tc.algorithm = info.algorithm;
    tc.scenario = layout->name;
    tc.out_dir = opt.checkpoint + "/finetune-" + layout->name;
    tc.sac.hidden = j.value("hidden", 256);
    tc.sac.batch_size = j.value("batch_size", 256);
    tc.updates_per_step = j.value("updates_per_step", 0.25);
    tc.replay_capacity = j.value("replay_capacity", 300000);
    learner::ParseNetworkLayout(j.value("networks", "ensemble"), &tc.sac.layout).IgnoreError();
    learner::ParseCriticInput(j.value("critic", "paper"), &tc.sac.critic).IgnoreError();
    tc.episode = bc.episode;
    tc.checkpoint_every = 0;
    tc.predictor = info.predictor;
    auto result = learner::Finetune(target, *ckpt, opt.episodes, tc);
    if (!result.ok()) return Fail("eval", std::string(result.status().message()));
    episodes = result->summaries;
  } else {
    return Fail("eval", "--protocol: must be 'frozen' or 'finetune'");
  }
  std::printf("checkpoint %s (%s trained on %s), scenario %s, protocol %s\n", ckpt->c_str(),
              info.algorithm.c_str(), info.scenario.c_str(), layout->name.c_str(),
              opt.protocol.c_str());
  std::printf("%s", sim::FormatSummary(sim::Summarize(episodes)).c_str());
  return 0;
}

}  // namespace

void AddTrainCommands(CLI::App* app, int* exit_code) {
  auto t = std::make_shared<TrainOptions>();
  auto* train = app->add_subcommand("train", "Train SAC hunters (checkpoints are resumable)");
  train->add_option("--algo", t->algo, "sac | sac-oracle (no delay) | s4ac (sac + ssig)")
      ->capture_default_str();
  train->add_option("--scenario", t->scenario, "scenario name or layout file")
      ->capture_default_str();
  train->add_option("--episodes", t->episodes, "training episodes (default: the preset's)");
  train->add_option("--out", t->out, "run folder (metrics.csv, eval.csv, checkpoints/)")
      ->required();
  train->add_flag("--resume", t->resume, "continue from the run folder's latest checkpoint");
  train->add_option("--preset", t->preset, "cpu-budget | paper")->capture_default_str();
  train->add_option("--server", t->server, "train in worlds of auvhunt-world servers ADDR[,ADDR]");
  train->add_option("--reward", t->reward, "paper | shaped | progress")->capture_default_str();
  train->add_option("--seed", t->seed, "seed of networks, sampling and episodes")
      ->capture_default_str();
  train->add_option("--envs", t->envs, "episodes stepped together (default: the preset's)");
  train->add_option("--critic", t->critic, "paper (all actions) | independent")
      ->capture_default_str();
  train->add_option("--networks", t->networks, "loop | ensemble | shared")->capture_default_str();
  train->add_option("--hidden", t->hidden, "hidden units per layer (default: the preset's)");
  train->add_option("--max-minutes", t->max_minutes, "stop with a checkpoint after this long");
  train->add_option("--delay", t->delay, "acoustic latency L (sac)")->capture_default_str();
  train->add_option("--update-period", t->update_period, "collaborator update period")
      ->capture_default_str();
  train->add_option("--loss", t->loss, "acoustic packet loss probability per link, [0, 1)")
      ->capture_default_str();
  train
      ->add_option("--extra-latency", t->extra_latency,
                   "random extra latency per packet, uniform 0..N steps")
      ->capture_default_str();
  train->add_option("--eval-every", t->eval_every, "episodes between frozen evaluations (0 = none)")
      ->capture_default_str();
  train->add_option("--eval-episodes", t->eval_episodes, "episodes per evaluation")
      ->capture_default_str();
  train->add_option("--updates-per-step", t->updates_per_step,
                    "gradient updates per transition (default: the preset's)");
  train->add_option("--warmup", t->warmup, "random-action transitions before updates");
  train
      ->add_option("--predictor", t->predictor,
                   "the observation's predictor slot: hold | dead_reckoning | kalman | mlp | "
                   "ssig | oracle")
      ->capture_default_str();
  train->add_option("--lr", t->lr, "Adam learning rate of actors, critics and alpha");
  train->add_option("--batch-size", t->batch_size, "minibatch size");
  train->add_option("--initial-alpha", t->initial_alpha, "initial entropy temperature (default 1)");
  train->add_flag("--relative-bearing", t->relative_bearing,
                  "observation variant: bearings relative to the heading (phi - psi)");
  train->add_flag("-q,--quiet", t->quiet, "no progress lines");
  train->callback([=]() { *exit_code = RunTrain(*t); });

  auto e = std::make_shared<EvalOptions>();
  auto* eval = app->add_subcommand("eval", "Evaluate trained hunters and print the summary table");
  eval->add_option("--checkpoint", e->checkpoint, "run folder or checkpoint folder")->required();
  eval->add_option("--scenario", e->scenario, "scenario name or layout file")
      ->capture_default_str();
  eval->add_option("--episodes", e->episodes, "episodes")->capture_default_str();
  eval->add_option("--protocol", e->protocol,
                   "frozen (deterministic, no learning) | finetune (keep learning, SPEC §5)")
      ->capture_default_str();
  eval->add_option("--server", e->server, "evaluate in remote worlds ADDR[,ADDR]");
  eval->add_option("--envs", e->envs, "episodes stepped together")->capture_default_str();
  eval->add_option("--threads", e->threads, "threads stepping the batch")->capture_default_str();
  eval->add_option("--loss", e->loss, "packet loss probability (default: as trained)");
  eval->add_option("--extra-latency", e->extra_latency,
                   "random extra latency 0..N steps (default: as trained)");
  eval->callback([=]() { *exit_code = RunEval(*e); });
}

}  // namespace auvhunt::cli
