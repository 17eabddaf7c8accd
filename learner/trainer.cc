#include "learner/trainer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"
#include "learner/exported_actor.h"
#include "learner/replay_buffer.h"
#include "learner/sac_agent.h"
#include "nlohmann/json.hpp"

namespace auvhunt::learner {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

absl::Status TrainConfig::Validate() const {
  if (episodes < 1) return absl::InvalidArgumentError("episodes: must be >= 1");
  if (warmup_steps < 0) return absl::InvalidArgumentError("warmup_steps: must be >= 0");
  if (!(updates_per_step >= 0 && updates_per_step <= 64)) {
    return absl::InvalidArgumentError("updates_per_step: must be in [0, 64]");
  }
  if (replay_capacity < 1000) return absl::InvalidArgumentError("replay_capacity: must be >= 1000");
  if (out_dir.empty()) return absl::InvalidArgumentError("out: a run folder is required");
  return sac.Validate();
}

namespace {

// Everything besides networks that a checkpoint restores.
struct Counters {
  int episodes = 0;
  int64_t env_steps = 0;
  int64_t next_episode = 0;  // oldest episode in progress (numbering for resumed envs)
  int first_success = -1;
  double updates_due = 0.0;
  double wall_s = 0.0;
  std::string rng;  // std::mt19937_64 state
};

nlohmann::json Describe(const TrainConfig& c, const sim::EnvSpec& spec) {
  std::vector<std::string> names;
  for (const auto& f : spec.observation) names.push_back(f.name);
  return {{"algorithm", c.algorithm},
          {"scenario", c.scenario},
          {"predictor", c.predictor},
          {"num_hunters", spec.num_hunters},
          {"observation", names},
          {"latency", c.episode.delay.latency},
          {"update_period", c.episode.delay.update_period},
          {"loss_probability", c.episode.delay.loss_probability},
          {"extra_latency_max", c.episode.delay.extra_latency_max},
          {"reward", sim::RewardPresetName(c.episode.reward)},
          {"relative_bearing", c.episode.relative_bearing},
          {"hidden", c.sac.hidden},
          {"networks", NetworkLayoutName(c.sac.layout)},
          {"critic", CriticInputName(c.sac.critic)},
          {"batch_size", c.sac.batch_size},
          {"gamma", c.sac.gamma},
          {"tau", c.sac.tau},
          {"lr", c.sac.actor_lr},
          {"warmup_steps", c.warmup_steps},
          {"updates_per_step", c.updates_per_step},
          {"replay_capacity", c.replay_capacity},
          {"seed", c.seed}};
}

absl::Status WriteText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) return absl::InternalError(absl::StrCat(tmp, ": write failed"));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return absl::InternalError(absl::StrCat(path, ": rename failed: ", ec.message()));
  return absl::OkStatus();
}

// Writes a checkpoint folder atomically: everything into ckpt-N.tmp, then a
// rename, then the `latest` pointer (itself replaced atomically).
absl::Status WriteCheckpoint(const TrainConfig& config, const sim::EnvSpec& spec,
                             const SacAgent& agent, const ReplayBuffer& buffer,
                             const Counters& counters) {
  const fs::path root = fs::path(config.out_dir) / "checkpoints";
  const std::string name = absl::StrFormat("ckpt-%06d", counters.episodes);
  const fs::path tmp = root / (name + ".tmp");
  const fs::path final_dir = root / name;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return absl::InternalError(absl::StrCat(tmp.string(), ": ", ec.message()));
  RETURN_IF_ERROR(agent.Save(tmp.string()));
  RETURN_IF_ERROR(buffer.Save((tmp / "replay.bin").string()));
  RETURN_IF_ERROR(agent.ExportActors((tmp / "actors.bin").string()));
  if (config.group_predictor != nullptr)
    RETURN_IF_ERROR(config.group_predictor->Save(tmp.string()));
  ActorInfo info;
  info.algorithm = config.algorithm;
  info.scenario = config.scenario;
  info.num_hunters = spec.num_hunters;
  info.obs_dim = spec.observation_size();
  info.hidden = config.sac.hidden;
  info.members = config.sac.layout == NetworkLayout::kShared ? 1 : spec.num_hunters;
  for (const auto& f : spec.observation) info.observation_names.push_back(f.name);
  info.latency = config.episode.delay.latency;
  info.update_period = config.episode.delay.update_period;
  info.loss_probability = config.episode.delay.loss_probability;
  info.extra_latency_max = config.episode.delay.extra_latency_max;
  info.reward = sim::RewardPresetName(config.episode.reward);
  info.relative_bearing = config.episode.relative_bearing;
  info.predictor = config.predictor;
  RETURN_IF_ERROR(WriteActorInfo(tmp.string(), info));
  nlohmann::json state = Describe(config, spec);
  state["episodes"] = counters.episodes;
  state["env_steps"] = counters.env_steps;
  state["next_episode"] = counters.next_episode;
  state["first_success"] = counters.first_success;
  state["updates_due"] = counters.updates_due;
  state["updates"] = agent.num_updates();
  state["wall_s"] = counters.wall_s;
  state["rng"] = counters.rng;
  RETURN_IF_ERROR(WriteText((tmp / "state.json").string(), state.dump(2) + "\n"));
  fs::remove_all(final_dir, ec);
  fs::rename(tmp, final_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(final_dir.string(), ": ", ec.message()));
  RETURN_IF_ERROR(WriteText((fs::path(config.out_dir) / "latest").string(), name + "\n"));
  // Keep the newest few.
  std::vector<fs::path> all;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("ckpt-", 0) == 0 && n.find(".tmp") == std::string::npos) all.push_back(e.path());
  }
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i + config.keep_checkpoints < all.size(); ++i) fs::remove_all(all[i], ec);
  return absl::OkStatus();
}

absl::StatusOr<nlohmann::json> ReadState(const std::string& ckpt) {
  std::ifstream in(ckpt + "/state.json");
  if (!in) return absl::NotFoundError(absl::StrCat(ckpt, ": no state.json"));
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(ckpt, "/state.json: ", e.what()));
  }
}

// The first difference between a checkpoint's description and this run's.
absl::Status CheckSameSetup(nlohmann::json saved, const nlohmann::json& now) {
  // Checkpoints from before the predictor slot had none: the stale view.
  if (!saved.contains("predictor")) saved["predictor"] = "hold";
  // ... and from before the lossy channel, a lossless one.
  if (!saved.contains("loss_probability")) saved["loss_probability"] = 0.0;
  if (!saved.contains("extra_latency_max")) saved["extra_latency_max"] = 0;
  for (const char* key : {"num_hunters", "observation", "latency", "update_period",
                          "loss_probability", "extra_latency_max", "reward", "predictor", "hidden",
                          "networks", "critic", "replay_capacity"}) {
    if (saved.value(key, nlohmann::json()) != now.value(key, nlohmann::json())) {
      return absl::InvalidArgumentError(
          absl::StrCat("checkpoint: ", key, " is ", saved.value(key, nlohmann::json()).dump(),
                       " there but ", now.value(key, nlohmann::json()).dump(), " here"));
    }
  }
  return absl::OkStatus();
}

class MetricsLog {
 public:
  // Opens `path`, keeping only rows of episodes < `keep` when resuming.
  MetricsLog(const std::string& path, const std::string& header, int keep, bool resume) {
    std::vector<std::string> rows;
    if (resume) {
      std::ifstream in(path);
      std::string line;
      std::getline(in, line);  // header
      while (std::getline(in, line) && static_cast<int>(rows.size()) < keep) rows.push_back(line);
    }
    out_.open(path, std::ios::trunc);
    out_ << header << "\n";
    for (const auto& r : rows) out_ << r << "\n";
    out_.flush();
  }
  void Row(const std::string& row) {
    out_ << row << "\n";
    out_.flush();
  }

 private:
  std::ofstream out_;
};

std::string FormatDuration(double s) {
  if (s < 90) return absl::StrFormat("%.0f s", s);
  if (s < 5400) return absl::StrFormat("%.0f min", s / 60);
  return absl::StrFormat("%.1f h", s / 3600);
}

}  // namespace

absl::StatusOr<std::string> LatestCheckpoint(const std::string& path) {
  std::error_code ec;
  if (fs::exists(fs::path(path) / "state.json", ec)) return path;
  std::ifstream in(fs::path(path) / "latest");
  std::string name;
  if (!in || !std::getline(in, name) || name.empty()) {
    return absl::NotFoundError(absl::StrCat(path, ": no checkpoint (no 'latest' file)"));
  }
  const fs::path dir = fs::path(path) / "checkpoints" / name;
  if (!fs::exists(dir / "state.json", ec)) {
    return absl::NotFoundError(absl::StrCat(dir.string(), ": checkpoint is missing"));
  }
  return dir.string();
}

absl::StatusOr<int64_t> CheckpointNextEpisode(const std::string& run_dir) {
  ASSIGN_OR_RETURN(std::string ckpt, LatestCheckpoint(run_dir));
  ASSIGN_OR_RETURN(nlohmann::json state, ReadState(ckpt));
  return state.value("next_episode", int64_t{0});
}

namespace {

absl::StatusOr<TrainResult> RunTraining(sim::BatchedEnv* env, sim::BatchedEnv* eval_env,
                                        const TrainConfig& config, const std::string& load_from,
                                        bool finetune, int finetune_episodes) {
  RETURN_IF_ERROR(config.Validate());
  const sim::EnvSpec& spec = env->spec();
  const int n = env->num_envs(), h = spec.num_hunters, d = spec.observation_size();
  const int g = spec.global_state_size();
  SacAgent agent(h, d, config.sac, config.seed);
  ReplayBuffer buffer(config.replay_capacity, h, d, g);
  Counters counters;
  std::mt19937_64 rng(config.seed ^ 0x9e3779b97f4a7c15ULL);
  std::error_code ec;
  fs::create_directories(config.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(config.out_dir, ": ", ec.message()));

  const nlohmann::json description = Describe(config, spec);
  if (!load_from.empty()) {
    ASSIGN_OR_RETURN(nlohmann::json state, ReadState(load_from));
    RETURN_IF_ERROR(CheckSameSetup(state, description));
    RETURN_IF_ERROR(agent.Load(load_from));
    if (config.group_predictor != nullptr) RETURN_IF_ERROR(config.group_predictor->Load(load_from));
    if (!finetune) {
      RETURN_IF_ERROR(buffer.Load(load_from + "/replay.bin"));
      counters.episodes = state.value("episodes", 0);
      counters.env_steps = state.value("env_steps", int64_t{0});
      counters.next_episode = state.value("next_episode", int64_t{0});
      counters.first_success = state.value("first_success", -1);
      counters.updates_due = state.value("updates_due", 0.0);
      counters.wall_s = state.value("wall_s", 0.0);
      std::istringstream rs(state.value("rng", std::string()));
      if (!(rs >> rng))
        return absl::InvalidArgumentError(absl::StrCat(load_from, ": bad rng state"));
    }
  }
  const int start_episodes = counters.episodes;
  const int64_t start_env_steps = counters.env_steps;
  const int target = finetune ? finetune_episodes : config.episodes;
  const int64_t episode_offset = counters.next_episode;  // env numbers restart at 0

  std::string header = "episode,seed_episode,outcome,steps,reward_per_step,return";
  for (int k = 0; k < sim::kNumRewardTerms; ++k)
    absl::StrAppend(&header, ",", sim::RewardTermName(k));
  absl::StrAppend(&header, ",env_steps,updates,critic_loss,actor_loss,alpha,entropy,wall_s");
  MetricsLog metrics(
      (fs::path(config.out_dir) / (finetune ? "finetune.csv" : "metrics.csv")).string(), header,
      start_episodes, !load_from.empty() && !finetune);
  MetricsLog evals((fs::path(config.out_dir) / "eval.csv").string(),
                   "episode,success,low,high,mean_steps,mean_reward_per_step", 1 << 30,
                   !load_from.empty() || finetune);

  sim::BatchStep step, next;
  RETURN_IF_ERROR(env->Reset(&step));
  std::vector<float> actions;
  std::vector<double> term_sums(static_cast<size_t>(n) * sim::kNumRewardTerms, 0.0);
  TransitionBatch batch;
  UpdateStats stats;
  const auto start = Clock::now();
  auto last_progress = start;
  std::deque<int> recent;  // last 100 outcomes (1 = capture)
  int successes = 0, finished_here = 0;
  std::vector<sim::EpisodeSummary> summaries;
  double recent_reward = 0.0;
  int next_eval =
      config.eval_every > 0 ? (counters.episodes / config.eval_every + 1) * config.eval_every : -1;
  int next_ckpt = config.checkpoint_every > 0
                      ? (counters.episodes / config.checkpoint_every + 1) * config.checkpoint_every
                      : -1;
  const bool warming = !finetune;
  bool stopped_by_time = false;

  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto checkpoint = [&]() -> absl::Status {
    if (finetune) return absl::OkStatus();
    std::ostringstream rs;
    rs << rng;
    counters.rng = rs.str();
    Counters c = counters;
    c.wall_s = counters.wall_s + elapsed();
    return WriteCheckpoint(config, spec, agent, buffer, c);
  };
  auto evaluate = [&]() -> absl::Status {
    if (eval_env == nullptr) return absl::OkStatus();
    struct Deterministic : sim::Policy {
      SacAgent* agent;
      void Act(const sim::BatchStep& s, std::vector<float>* a) override {
        agent->Act(s.observation, static_cast<int>(s.episode.size()), true, a);
      }
    } policy;
    policy.agent = &agent;
    ASSIGN_OR_RETURN(auto results, sim::RunEpisodes(eval_env, &policy, config.eval_episodes));
    const auto s = sim::Summarize(results);
    evals.Row(absl::StrFormat("%d,%.4f,%.4f,%.4f,%.1f,%.4f", counters.episodes, s.success.rate,
                              s.success.low, s.success.high, s.mean_steps, s.mean_reward_per_step));
    if (config.progress) {
      std::fprintf(stderr, "  eval after %d episodes: success %.0f %% (%d/%d), mean steps %.0f\n",
                   counters.episodes, 100 * s.success.rate, s.success.successes, s.success.trials,
                   s.mean_steps);
    }
    return absl::OkStatus();
  };

  while (finished_here < target - (finetune ? 0 : start_episodes)) {
    if (warming && counters.env_steps < config.warmup_steps && load_from.empty()) {
      actions.resize(static_cast<size_t>(n) * h * 3);
      std::uniform_real_distribution<float> u(-1.0f, 1.0f);
      for (auto& a : actions) a = u(rng);
    } else {
      agent.Act(step.observation, n, /*deterministic=*/false, &actions);
    }
    RETURN_IF_ERROR(env->Step(actions, &next));
    buffer.Add(step, actions, next);
    counters.env_steps += n;
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < h; ++i) {
        for (int t = 0; t < sim::kNumRewardTerms; ++t) {
          term_sums[k * sim::kNumRewardTerms + t] +=
              next.reward_terms[(static_cast<size_t>(k) * h + i) * sim::kNumRewardTerms + t] / h;
        }
      }
    }
    for (const auto& e : next.ended) {
      const bool captured = e.outcome == sim::Outcome::kCapture;
      if (captured && counters.first_success < 0) counters.first_success = counters.episodes;
      successes += captured;
      recent.push_back(captured);
      recent_reward = 0.99 * recent_reward + 0.01 * e.mean_reward_per_step;
      if (recent.size() > 100) recent.pop_front();
      std::string row = absl::StrFormat("%d,%d,%s,%d,%.5f,%.3f", counters.episodes,
                                        e.episode + episode_offset, sim::OutcomeName(e.outcome),
                                        e.steps, e.mean_reward_per_step, e.mean_return);
      for (int t = 0; t < sim::kNumRewardTerms; ++t) {
        absl::StrAppendFormat(&row, ",%.3f", term_sums[e.env * sim::kNumRewardTerms + t]);
        term_sums[e.env * sim::kNumRewardTerms + t] = 0.0;
      }
      absl::StrAppendFormat(&row, ",%d,%d,%.4f,%.4f,%.5f,%.3f,%.1f", counters.env_steps,
                            agent.num_updates(), stats.critic_loss, stats.actor_loss, stats.alpha,
                            stats.entropy, counters.wall_s + elapsed());
      metrics.Row(row);
      summaries.push_back(e);
      ++counters.episodes;
      ++finished_here;
    }
    // A resumed run restarts the episodes in progress, from the oldest.
    counters.next_episode =
        *std::min_element(next.episode.begin(), next.episode.end()) + episode_offset;

    // Updates.
    if (counters.env_steps >= config.warmup_steps || !load_from.empty() || finetune) {
      counters.updates_due += n * config.updates_per_step;
      while (counters.updates_due >= 1.0 && buffer.size() >= config.sac.batch_size) {
        buffer.Sample(config.sac.batch_size, &rng, &batch);
        stats = agent.Update(batch);
        counters.updates_due -= 1.0;
      }
    }
    std::swap(step, next);

    if (next_eval > 0 && counters.episodes >= next_eval) {
      RETURN_IF_ERROR(evaluate());
      next_eval += config.eval_every;
    }
    if (next_ckpt > 0 && counters.episodes >= next_ckpt) {
      RETURN_IF_ERROR(checkpoint());
      next_ckpt += config.checkpoint_every;
    }
    const auto now = Clock::now();
    if (config.progress && now - last_progress > std::chrono::seconds(10)) {
      last_progress = now;
      const double secs = elapsed();
      const double rate = finished_here > 0 ? secs / finished_here : 0.0;
      const int left = target - (finetune ? 0 : start_episodes) - finished_here;
      int recent_success = 0;
      for (int r : recent) recent_success += r;
      std::fprintf(stderr,
                   "  episode %d/%d | %lld transitions | %lld updates | success(last %zu) %d | "
                   "reward/step %.3f | alpha %.3f | %.0f steps/s | ETA %s\n",
                   counters.episodes, finetune ? target : config.episodes,
                   static_cast<long long>(counters.env_steps),
                   static_cast<long long>(agent.num_updates()), recent.size(), recent_success,
                   recent_reward, stats.alpha,
                   (counters.env_steps - start_env_steps) / std::max(1e-9, secs),
                   FormatDuration(rate * left).c_str());
    }
    if (config.max_wall_s > 0 && elapsed() > config.max_wall_s) {
      stopped_by_time = true;
      break;
    }
  }
  RETURN_IF_ERROR(checkpoint());
  TrainResult result;
  result.episodes = counters.episodes;
  result.env_steps = counters.env_steps;
  result.updates = agent.num_updates();
  result.first_success_episode = counters.first_success;
  result.success = sim::WilsonInterval(successes, finished_here);
  result.wall_s = elapsed();
  result.total_wall_s = counters.wall_s + result.wall_s;
  result.finished = !stopped_by_time;
  result.summaries = std::move(summaries);
  return result;
}

}  // namespace

absl::StatusOr<TrainResult> Train(sim::BatchedEnv* env, sim::BatchedEnv* eval_env,
                                  const TrainConfig& config) {
  std::string load_from;
  if (config.resume) {
    auto latest = LatestCheckpoint(config.out_dir);
    if (latest.ok()) {
      load_from = *latest;
    } else if (latest.status().code() != absl::StatusCode::kNotFound) {
      return latest.status();
    }
  }
  return RunTraining(env, eval_env, config, load_from, /*finetune=*/false, 0);
}

absl::StatusOr<TrainResult> Finetune(sim::BatchedEnv* env, const std::string& checkpoint,
                                     int episodes, const TrainConfig& config) {
  ASSIGN_OR_RETURN(std::string ckpt, LatestCheckpoint(checkpoint));
  return RunTraining(env, nullptr, config, ckpt, /*finetune=*/true, episodes);
}

}  // namespace auvhunt::learner
