// The on-policy training loop (TrainOnPolicy, learner/trainer.h): rollouts of
// N envs × T steps, GAE across the same-step auto-reset, PPO updates, the
// curriculum, milestones, metrics and checkpoints.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"
#include "learner/checkpoint.h"
#include "learner/collective.h"
#include "learner/curriculum_run.h"
#include "learner/mappo_agent.h"
#include "learner/ppo_math.h"
#include "learner/rank_sync.h"
#include "learner/replay_buffer.h"
#include "learner/train_log.h"
#include "learner/trainer.h"
#include "nlohmann/json.hpp"
#include "sim/observation_codec.h"

namespace auvhunt::learner {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The rollout being collected: one row per (step, env, hunter).
struct Rollout {
  PpoBatch batch;
  GaeInputs gae;
};

class OnPolicyLoop {
 public:
  // `finetune_from`: a checkpoint whose team keeps learning on the full task
  // (the finetune protocol) until `finetune_episodes` episodes have ended; ""
  // for a training run.
  OnPolicyLoop(sim::BatchedEnv* env, sim::BatchedEnv* eval_env, const TrainConfig& config,
               std::string finetune_from = "", int finetune_episodes = 0)
      : env_(env),
        eval_env_(eval_env),
        config_(config),
        spec_(env->spec()),
        codec_(spec_),
        n_(env->num_envs()),
        h_(spec_.num_hunters),
        d_(spec_.observation_size()),
        c_(codec_.central_state_size()),
        v_(c_ + d_ + kLevelFeatures),
        agent_(h_, d_, v_, config.mappo, config.seed),
        empty_replay_(1, h_, d_, spec_.global_state_size()),
        term_sums_(n_, h_),
        finetune_from_(std::move(finetune_from)),
        finetune_episodes_(finetune_episodes) {
    // Fine-tuning is on the full task (docs/model.md#evaluation-protocols).
    if (config.curriculum != nullptr && finetune_from_.empty()) {
      curriculum_ = std::make_unique<CurriculumRun>(*config.curriculum, config.seed);
    }
    agent_.set_collective(config.collective);
  }

  absl::StatusOr<TrainResult> Run();

 private:
  absl::Status Load(const std::string& from);
  // What a session does before its first rollout: the checkpoint (resume)
  // or the fine-tuned team loaded, the logs opened, the curriculum attached.
  absl::Status Prepare();
  // After the last rollout: the checkpoint (or the fine-tuned actors), the
  // last progress line and the session's result.
  absl::StatusOr<TrainResult> Finish(bool stopped, bool by_request);
  absl::Status Collect();
  absl::Status Learn();
  void RecordEnded(const sim::BatchStep& step);
  // Data-parallel ranks (docs/distributed.md). ShareStart: every rank takes
  // rank 0's agent, curriculum and counters. ShareEnded: the episodes every
  // rank ended in this rollout are counted on every rank in rank order
  // (curriculum, counters; rank 0 writes their rows), and the ranks agree on
  // the next episode number. ShareStop: whether any rank stops.
  absl::Status ShareStart(bool loaded);
  absl::Status ShareEnded();
  void CountEnded(const EndedEpisode& e, int rank);
  // What every ended episode counts for: the first success, the session's
  // successes (when `counted`), the progress line's recent episodes.
  void CountOutcome(const CurriculumOutcome& at, bool captured, double reward_per_step,
                    bool counted);
  // Its metrics.csv row, numbered counters_.episodes.
  EpisodeRow RowOf(const sim::EpisodeSummary& e, int64_t seed_episode, int level,
                   bool level_capture) const;
  absl::Status ShareStop(bool* stop);
  // True when the wall-time cap passed or a stop was requested (then
  // *by_request too).
  bool StopAsked(bool* by_request) const;
  // A failed rollout or update of a run on ranks (a rank stopped): rank 0
  // checkpoints the last whole iteration (`at_start`: the counters before a
  // failed rollout; null: the agent before a failed update) and returns
  // `failure`.
  absl::Status SaveAfterFailure(const absl::Status& failure, const CheckpointCounters* at_start);
  // Rank 0 keeps the agent before each update (a packed folder, in memory)
  // and puts it back after a failed one.
  absl::Status SnapshotAgent();
  absl::Status RestoreSnapshot();
  // A scratch folder of this process's rank in the temporary folder.
  fs::path Scratch(const char* what) const;
  bool ranks() const { return config_.collective != nullptr && config_.collective->distributed(); }
  int rank() const { return ranks() ? config_.collective->rank() : 0; }
  int world() const { return ranks() ? config_.collective->world_size() : 1; }
  // Only rank 0 writes the run folder.
  bool writer() const { return rank() == 0; }
  // Value input rows [N][H][V] of `obs`/`global` with env k at level levels[k].
  void ValueInputs(const std::vector<float>& obs, const std::vector<float>& global,
                   const std::vector<int>& levels, std::vector<float>* out) const;
  // Only rank 0 writes; a no-op on the others.
  absl::Status Checkpoint();
  // Before a checkpoint of a run on ranks: the ranks compare their
  // parameters and, when they drifted apart, all take rank 0's (said on
  // stderr, with every rank's checksum).
  absl::Status AlignRanks();
  absl::Status Evaluate();
  // With a curriculum: keeps the actors that filled the newest level's
  // window with the most captures so far in RUN/best-level (the milestones
  // evaluate the full task, which a run below it never captures).
  absl::Status KeepBestLevel();
  void PrintProgress(bool force);
  int LevelOf(int64_t env_episode) const {
    return curriculum_ ? curriculum_->LevelOf(env_episode) : -1;
  }
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  sim::BatchedEnv* env_;
  sim::BatchedEnv* eval_env_;
  const TrainConfig& config_;
  const sim::EnvSpec spec_;
  const sim::ObservationCodec codec_;
  const int n_, h_, d_, c_, v_;
  MappoAgent agent_;
  ReplayBuffer empty_replay_;  // checkpoints hold no replay
  std::unique_ptr<CurriculumRun> curriculum_;
  CheckpointCounters counters_;
  int64_t episode_offset_ = 0;
  int64_t start_env_steps_ = 0;
  int successes_ = 0, finished_here_ = 0;
  double best_milestone_ = -1.0;
  BestLevelWindow best_level_;  // what RUN/best-level holds
  std::unique_ptr<CsvLog> metrics_, evals_;
  sim::BatchStep step_, next_;
  Rollout rollout_;
  std::vector<float> u_, logp_, actions_, values_, value_in_, final_in_, final_values_;
  std::vector<int> levels_;
  EpisodeTermSums term_sums_;
  PpoStats stats_;
  std::deque<int> recent_;  // last 100 episodes at the current level (1 = capture)
  double recent_reward_ = 0.0;
  std::vector<sim::EpisodeSummary> summaries_;
  std::vector<EndedEpisode> pending_;  // this rank's ended episodes, until shared
  std::string snapshot_;               // rank 0: the agent before the running update (PackFolder)
  bool rank_column_ = false;           // metrics.csv has a last column "rank"
  Clock::time_point start_, last_progress_;
  double collect_s_ = 0.0, learn_s_ = 0.0;  // this session's rollouts and updates
  int iterations_ = 0;
  const std::string finetune_from_;
  const int finetune_episodes_;
  bool finetune() const { return !finetune_from_.empty(); }
  // True while the session has more to do.
  bool Continues() const {
    return finetune() ? finished_here_ < finetune_episodes_
                      : counters_.env_steps < config_.mappo.env_steps;
  }
};

void OnPolicyLoop::ValueInputs(const std::vector<float>& obs, const std::vector<float>& global,
                               const std::vector<int>& levels, std::vector<float>* out) const {
  const int g = spec_.global_state_size();
  out->resize(static_cast<size_t>(n_) * h_ * v_);
  for (int k = 0; k < n_; ++k) {
    float level[kLevelFeatures];
    const sim::Difficulty task;
    LevelFeatures(levels[k] >= 0 ? curriculum_->curriculum().difficulty(levels[k]) : task,
                  config_.capture, h_, level);
    for (int i = 0; i < h_; ++i) {
      float* row = out->data() + (static_cast<size_t>(k) * h_ + i) * v_;
      codec_.CentralState(global.data() + static_cast<size_t>(k) * g, i, row);
      std::copy_n(obs.data() + (static_cast<size_t>(k) * h_ + i) * d_, d_, row + c_);
      std::copy_n(level, kLevelFeatures, row + c_ + d_);
    }
  }
}

absl::Status OnPolicyLoop::Load(const std::string& from) {
  RETURN_IF_ERROR(CheckSameSetup(from, config_, spec_));
  RETURN_IF_ERROR(agent_.Load(from));
  if (config_.group_predictor != nullptr) RETURN_IF_ERROR(config_.group_predictor->Load(from));
  ASSIGN_OR_RETURN(counters_, ReadCounters(from));
  const nlohmann::json state =
      nlohmann::json::parse(agent_.trainer_state(), nullptr, /*allow_exceptions=*/false);
  const bool saved = !state.is_discarded() && state.contains("curriculum");
  RETURN_IF_ERROR(
      RestoreCurriculum(from, saved ? state["curriculum"].dump() : "", curriculum_.get()));
  std::fprintf(stderr, "resumed from %s (episode %d, %lld env-steps%s)\n",
               fs::path(from).filename().c_str(), counters_.episodes,
               static_cast<long long>(counters_.env_steps),
               curriculum_ ? absl::StrCat(", level ", curriculum_->level()).c_str() : "");
  return absl::OkStatus();
}

absl::Status OnPolicyLoop::Prepare() {
  std::error_code ec;
  if (writer()) fs::create_directories(config_.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(config_.out_dir, ": ", ec.message()));
  bool loaded = false;
  if (!writer()) {
    // Rank 0 alone reads the run folder; ShareStart brings its state.
  } else if (finetune()) {
    RETURN_IF_ERROR(CheckSameSetup(finetune_from_, config_, spec_));
    RETURN_IF_ERROR(agent_.Load(finetune_from_));
    if (config_.group_predictor != nullptr) {
      RETURN_IF_ERROR(config_.group_predictor->Load(finetune_from_));
    }
  } else if (config_.resume) {
    auto latest = LatestCheckpoint(config_.out_dir);
    if (latest.ok()) {
      RETURN_IF_ERROR(Load(*latest));
      loaded = true;
    } else if (latest.status().code() != absl::StatusCode::kNotFound) {
      return latest.status();
    }
  }
  if (!loaded) counters_.run_id = NewRunId();
  if (ranks()) RETURN_IF_ERROR(ShareStart(loaded));
  if (ranks() && config_.first_episode >= 0) counters_.next_episode = config_.first_episode;
  episode_offset_ = counters_.next_episode;
  start_env_steps_ = counters_.env_steps;
  if (curriculum_) RETURN_IF_ERROR(curriculum_->Attach(env_));
  if (!writer()) return env_->Reset(&step_);
  const fs::path out(config_.out_dir);
  const std::string metrics_path = (out / "metrics.csv").string();
  const bool had_rank_column = loaded && CsvHasRankColumn(metrics_path);
  rank_column_ = ranks() || had_rank_column;
  KeptRows metrics_rows, eval_rows;
  if (loaded) {
    metrics_rows.max_rows = counters_.episodes;
    // A run of one process, resumed on ranks: its rows were rank 0's.
    if (rank_column_ && !had_rank_column) metrics_rows.row_suffix = ",0";
    eval_rows.max_rows = std::numeric_limits<int64_t>::max();
    eval_rows.max_first_column = counters_.episodes;
  }
  ASSIGN_OR_RETURN(
      metrics_, CsvLog::Open((out / (finetune() ? "finetune.csv" : "metrics.csv")).string(),
                             MetricsHeader(curriculum_ != nullptr) + (rank_column_ ? ",rank" : ""),
                             metrics_rows));
  if (!finetune()) {
    ASSIGN_OR_RETURN(evals_, CsvLog::Open((out / "eval.csv").string(), EvalHeader(), eval_rows));
    if (!loaded) fs::remove_all(out / "best", ec);
    if (!loaded) fs::remove_all(out / "best-level", ec);
    best_milestone_ = loaded ? BestMilestoneSuccess(config_.out_dir) : -1.0;
    if (loaded) best_level_ = ReadBestLevelWindow(config_.out_dir);
  }
  return env_->Reset(&step_);
}

absl::Status OnPolicyLoop::ShareStart(bool loaded) {
  const fs::path scratch = Scratch("agent");
  std::error_code ec;
  fs::remove_all(scratch, ec);
  auto remove = absl::MakeCleanup([&] {
    std::error_code ignored;
    fs::remove_all(scratch, ignored);
  });
  std::string agent, counters;
  if (writer()) {
    fs::create_directories(scratch, ec);
    if (!loaded) agent_.set_trainer_state("");
    RETURN_IF_ERROR(agent_.Save(scratch.string()));
    ASSIGN_OR_RETURN(agent, PackFolder(scratch.string()));
    counters = nlohmann::json{{"loaded", loaded},
                              {"episodes", counters_.episodes},
                              {"env_steps", counters_.env_steps},
                              {"next_episode", counters_.next_episode},
                              {"first_success", counters_.first_success},
                              {"wall_s", counters_.wall_s},
                              {"run_id", counters_.run_id}}
                   .dump();
  }
  RETURN_IF_ERROR(config_.collective->Broadcast(&agent));
  RETURN_IF_ERROR(config_.collective->Broadcast(&counters));
  if (!writer()) {
    RETURN_IF_ERROR(UnpackFolder(agent, scratch.string()));
    RETURN_IF_ERROR(agent_.Load(scratch.string()));
    const nlohmann::json c = nlohmann::json::parse(counters);
    counters_.episodes = c["episodes"];
    counters_.env_steps = c["env_steps"];
    counters_.next_episode = c["next_episode"];
    counters_.first_success = c["first_success"];
    counters_.wall_s = c["wall_s"];
    counters_.run_id = c["run_id"];
    if (c["loaded"].get<bool>() && curriculum_) {
      const nlohmann::json state =
          nlohmann::json::parse(agent_.trainer_state(), nullptr, /*allow_exceptions=*/false);
      if (!state.is_discarded() && state.contains("curriculum")) {
        RETURN_IF_ERROR(curriculum_->RestoreState(state["curriculum"].dump()));
      }
    }
    // Rank 0's restored generator would sample what rank 0 samples.
    agent_.ReseedSampling(config_.seed * 1000003 + static_cast<uint64_t>(rank()) * 7919 +
                          static_cast<uint64_t>(counters_.env_steps));
  }
  return absl::OkStatus();
}

fs::path OnPolicyLoop::Scratch(const char* what) const {
  return fs::temp_directory_path() /
         absl::StrCat("auvhunt-rank-", getpid(), "-", rank(), "-", what);
}

absl::Status OnPolicyLoop::SnapshotAgent() {
  const fs::path scratch = Scratch("snapshot");
  auto remove = absl::MakeCleanup([&] {
    std::error_code ec;
    fs::remove_all(scratch, ec);
  });
  std::error_code ec;
  fs::create_directories(scratch, ec);
  RETURN_IF_ERROR(agent_.Save(scratch.string()));
  ASSIGN_OR_RETURN(snapshot_, PackFolder(scratch.string()));
  return absl::OkStatus();
}

absl::Status OnPolicyLoop::RestoreSnapshot() {
  const fs::path scratch = Scratch("snapshot");
  auto remove = absl::MakeCleanup([&] {
    std::error_code ec;
    fs::remove_all(scratch, ec);
  });
  RETURN_IF_ERROR(UnpackFolder(snapshot_, scratch.string()));
  return agent_.Load(scratch.string());
}

absl::StatusOr<TrainResult> OnPolicyLoop::Run() {
  RETURN_IF_ERROR(Prepare());
  start_ = last_progress_ = Clock::now();
  const MappoConfig& m = config_.mappo;
  auto next_at = [&](int64_t every) {
    return every > 0 ? (counters_.env_steps / every + 1) * every : -1;
  };
  int64_t next_eval = finetune() ? -1 : next_at(m.eval_every_steps);
  int64_t next_ckpt = finetune() ? -1 : next_at(m.checkpoint_every_steps);
  bool stopped = false, by_request = false;
  while (Continues()) {
    const auto t0 = Clock::now();
    const CheckpointCounters at_start = counters_;
    if (absl::Status s = Collect(); !s.ok()) return SaveAfterFailure(s, &at_start);
    RETURN_IF_ERROR(KeepBestLevel());  // the actors that collected this window
    const auto t1 = Clock::now();
    if (ranks() && writer()) RETURN_IF_ERROR(SnapshotAgent());
    if (absl::Status s = Learn(); !s.ok()) return SaveAfterFailure(s, nullptr);
    collect_s_ += std::chrono::duration<double>(t1 - t0).count();
    learn_s_ += std::chrono::duration<double>(Clock::now() - t1).count();
    ++iterations_;
    if (ranks()) {
      // Every rank stops at the same iteration, with one checkpoint.
      stopped = StopAsked(&by_request);
      if (absl::Status s = ShareStop(&stopped); !s.ok()) {
        return SaveAfterFailure(s, &counters_);  // the iteration is whole
      }
    }
    if (next_eval > 0 && counters_.env_steps >= next_eval) {
      RETURN_IF_ERROR(Evaluate());
      next_eval = next_at(m.eval_every_steps);
    }
    if (next_ckpt > 0 && counters_.env_steps >= next_ckpt) {
      RETURN_IF_ERROR(AlignRanks());
      RETURN_IF_ERROR(Checkpoint());
      next_ckpt = next_at(m.checkpoint_every_steps);
    }
    PrintProgress(false);
    if (!ranks()) stopped = StopAsked(&by_request);
    if (stopped) break;
  }
  return Finish(stopped, by_request);
}

bool OnPolicyLoop::StopAsked(bool* by_request) const {
  if (config_.stop_requested && config_.stop_requested()) return *by_request = true;
  return config_.max_wall_s > 0 && Elapsed() > config_.max_wall_s;
}

absl::Status OnPolicyLoop::SaveAfterFailure(const absl::Status& failure,
                                            const CheckpointCounters* at_start) {
  if (!ranks() || !writer()) return failure;
  if (at_start != nullptr) {
    counters_ = *at_start;  // the rollout's episodes were not counted
  } else if (absl::Status s = RestoreSnapshot(); !s.ok()) {
    return failure;  // the update had begun: the last checkpoint stands
  }
  const absl::Status saved = Checkpoint();
  std::fprintf(stderr, "%s\n",
               saved.ok() ? "a checkpoint of the last whole iteration was written"
                          : absl::StrCat("no checkpoint: ", saved.message()).c_str());
  return failure;
}

absl::StatusOr<TrainResult> OnPolicyLoop::Finish(bool stopped, bool by_request) {
  if (finetune()) {
    // The team fine-tuning ends with (`eval --checkpoint FINETUNE_DIR/actors`);
    // its episodes are the first `finetune_episodes_` that ended.
    CheckpointCounters c = counters_;
    c.wall_s = Elapsed();
    RETURN_IF_ERROR(WriteActorsFolder(
        config_, spec_, agent_, c, "actors",
        {{"finetuned_on", config_.scenario}, {"finetune_episodes", finetune_episodes_}}));
  } else {
    RETURN_IF_ERROR(AlignRanks());
    RETURN_IF_ERROR(Checkpoint());
  }
  PrintProgress(true);
  TrainResult result;
  result.episodes = counters_.episodes;
  result.env_steps = counters_.env_steps;
  result.updates = agent_.num_updates();
  result.first_success_episode = counters_.first_success;
  result.success = sim::WilsonInterval(
      successes_, finetune() ? std::min(finished_here_, finetune_episodes_) : finished_here_);
  result.wall_s = Elapsed();
  result.total_wall_s = counters_.wall_s + result.wall_s;
  result.finished = !stopped;
  result.stop_requested = by_request;
  result.summaries = std::move(summaries_);
  return result;
}

absl::Status OnPolicyLoop::Collect() {
  const int t_count = config_.mappo.rollout_steps, j_count = n_ * h_;
  PpoBatch& b = rollout_.batch;
  GaeInputs& g = rollout_.gae;
  b.size = static_cast<int64_t>(t_count) * j_count;
  b.obs.resize(b.size * d_);
  b.value_in.resize(b.size * v_);
  b.u.resize(b.size * 3);
  b.log_prob.resize(b.size);
  g.steps = t_count;
  g.streams = j_count;
  g.gamma = config_.mappo.gamma;
  g.lambda = config_.mappo.lambda;
  for (auto* v : {&g.reward, &g.value, &g.next_value}) v->assign(b.size, 0.0f);
  g.terminated.assign(b.size, 0);
  g.ended.assign(b.size, 0);
  levels_.resize(n_);
  for (int t = 0; t < t_count; ++t) {
    const size_t row0 = static_cast<size_t>(t) * j_count;
    for (int k = 0; k < n_; ++k) levels_[k] = LevelOf(step_.episode[k]);
    ValueInputs(step_.observation, step_.global_state, levels_, &value_in_);
    agent_.Sample(step_.observation, n_, &u_, &logp_, &actions_);
    agent_.Values(value_in_, j_count, &values_);
    std::copy(step_.observation.begin(), step_.observation.end(), b.obs.begin() + row0 * d_);
    std::copy(value_in_.begin(), value_in_.end(), b.value_in.begin() + row0 * v_);
    std::copy(u_.begin(), u_.end(), b.u.begin() + row0 * 3);
    std::copy(logp_.begin(), logp_.end(), b.log_prob.begin() + row0);
    std::copy(values_.begin(), values_.end(), g.value.begin() + row0);
    RETURN_IF_ERROR(env_->Step(actions_, &next_));
    // A time-limit end bootstraps from V on the final state, at the ended
    // episode's level.
    ValueInputs(next_.final_observation, next_.final_global_state, levels_, &final_in_);
    bool any_truncated = false;
    for (int k = 0; k < n_; ++k) any_truncated |= next_.truncated[k] != 0;
    if (any_truncated) agent_.Values(final_in_, j_count, &final_values_);
    for (int k = 0; k < n_; ++k) {
      for (int i = 0; i < h_; ++i) {
        const size_t at = row0 + static_cast<size_t>(k) * h_ + i;
        g.reward[at] = next_.reward[static_cast<size_t>(k) * h_ + i];
        g.terminated[at] = next_.terminated[k];
        g.ended[at] = next_.terminated[k] || next_.truncated[k];
        if (next_.truncated[k]) g.next_value[at] = final_values_[static_cast<size_t>(k) * h_ + i];
      }
    }
    if (t > 0) {
      const size_t prev = row0 - j_count;
      for (int j = 0; j < j_count; ++j) {
        if (!g.ended[prev + j]) g.next_value[prev + j] = values_[j];
      }
    }
    counters_.env_steps += static_cast<int64_t>(n_) * world();
    RecordEnded(next_);
    if (!ranks()) {
      counters_.next_episode =
          *std::min_element(next_.episode.begin(), next_.episode.end()) + episode_offset_;
    }
    std::swap(step_, next_);
  }
  if (ranks()) RETURN_IF_ERROR(ShareEnded());
  // The rollout's last step bootstraps from V on its observation.
  for (int k = 0; k < n_; ++k) levels_[k] = LevelOf(step_.episode[k]);
  ValueInputs(step_.observation, step_.global_state, levels_, &value_in_);
  agent_.Values(value_in_, j_count, &values_);
  const size_t last = static_cast<size_t>(t_count - 1) * j_count;
  for (int j = 0; j < j_count; ++j) {
    if (!g.ended[last + j]) g.next_value[last + j] = values_[j];
  }
  return absl::OkStatus();
}

absl::Status OnPolicyLoop::Learn() {
  ComputeGae(rollout_.gae, &rollout_.batch.advantage, &rollout_.batch.ret);
  ASSIGN_OR_RETURN(stats_, agent_.Learn(rollout_.batch));
  return absl::OkStatus();
}

absl::Status OnPolicyLoop::ShareEnded() {
  ASSIGN_OR_RETURN(const std::vector<std::string> all,
                   config_.collective->AllGather(EncodeEnded(pending_)));
  pending_.clear();
  // The next global episode this rank would start, past its running ones; a
  // resume starts past every episode any rank began
  // (docs/distributed.md#episode-seeds). Both collectives come before any
  // counting, so a failed one leaves the curriculum and counters as they were.
  const int64_t newest = *std::max_element(step_.episode.begin(), step_.episode.end());
  std::vector<int64_t> next{episode_offset_ + rank() + world() * (newest + 1)};
  RETURN_IF_ERROR(config_.collective->AllReduceMax(&next));
  std::vector<std::vector<EndedEpisode>> ended;
  for (const std::string& text : all) {
    ASSIGN_OR_RETURN(std::vector<EndedEpisode> one, DecodeEnded(text));
    ended.push_back(std::move(one));
  }
  for (int r = 0; r < static_cast<int>(ended.size()); ++r) {
    for (const auto& e : ended[r]) CountEnded(e, r);
  }
  counters_.next_episode = next[0];
  return absl::OkStatus();
}

void OnPolicyLoop::CountEnded(const EndedEpisode& e, int rank) {
  CurriculumOutcome at{-1, true, false};
  if (curriculum_) {
    at = curriculum_->RecordAt(e.level, e.captured, counters_.episodes + 1, counters_.env_steps);
  }
  CountOutcome(at, e.captured, e.reward_per_step, /*counted=*/true);
  if (writer()) metrics_->Row(absl::StrCat(counters_.episodes, e.row_tail, ",", rank));
  ++counters_.episodes;
  ++finished_here_;
}

void OnPolicyLoop::CountOutcome(const CurriculumOutcome& at, bool captured, double reward_per_step,
                                bool counted) {
  if (captured && at.task && counters_.first_success < 0) {
    counters_.first_success = counters_.episodes;
  }
  successes_ += counted && captured && at.task;
  if (at.promoted) {
    recent_.clear();
  } else if (!curriculum_ || at.level == curriculum_->level()) {
    recent_.push_back(captured);
    if (recent_.size() > 100) recent_.pop_front();
  }
  recent_reward_ = 0.99 * recent_reward_ + 0.01 * reward_per_step;
}

EpisodeRow OnPolicyLoop::RowOf(const sim::EpisodeSummary& e, int64_t seed_episode, int level,
                               bool level_capture) const {
  EpisodeRow row;
  row.index = counters_.episodes;
  row.seed_episode = seed_episode;
  row.summary = &e;
  row.term_sums = term_sums_.of(e.env);
  row.env_steps = counters_.env_steps;
  row.updates = agent_.num_updates();
  row.stats.critic_loss = stats_.value_loss;
  row.stats.actor_loss = stats_.policy_loss;
  row.stats.alpha = stats_.log_std;
  row.stats.entropy = stats_.entropy;
  row.wall_s = counters_.wall_s + Elapsed();
  row.level = level;
  row.level_capture = level_capture;
  return row;
}

absl::Status OnPolicyLoop::ShareStop(bool* stop) {
  std::vector<int64_t> shared{*stop ? 1 : 0};
  RETURN_IF_ERROR(config_.collective->AllReduceMax(&shared));
  *stop = shared[0] != 0;
  return absl::OkStatus();
}

void OnPolicyLoop::RecordEnded(const sim::BatchStep& step) {
  term_sums_.Add(step);
  if (ranks()) {
    for (const auto& e : step.ended) {
      const bool captured = e.outcome == sim::Outcome::kCapture;
      EndedEpisode ended;
      ended.level = curriculum_ ? curriculum_->TakeLevel(e.episode) : -1;
      ended.captured = captured;
      ended.reward_per_step = e.mean_reward_per_step;
      const EpisodeRow row =
          RowOf(e, episode_offset_ + rank() + world() * e.episode, ended.level,
                captured && curriculum_ && !curriculum_->curriculum().IsTask(ended.level));
      const std::string text = MetricsRow(row);
      ended.row_tail = text.substr(text.find(','));
      pending_.push_back(std::move(ended));
      term_sums_.Clear(e.env);
      summaries_.push_back(e);
    }
    return;
  }
  for (const auto& e : step.ended) {
    const bool captured = e.outcome == sim::Outcome::kCapture;
    CurriculumOutcome at{-1, true, false};
    if (curriculum_) {
      at = curriculum_->Record(e.episode, captured, counters_.episodes + 1, counters_.env_steps);
    }
    // Fine-tuning counts its first finetune_episodes_ episodes only (a
    // rollout ends past them).
    const bool counted = !finetune() || finished_here_ < finetune_episodes_;
    CountOutcome(at, captured, e.mean_reward_per_step, counted);
    const EpisodeRow row = RowOf(e, e.episode + episode_offset_, at.level, captured && !at.task);
    metrics_->Row(rank_column_ ? MetricsRow(row) + ",0" : MetricsRow(row));
    term_sums_.Clear(e.env);
    if (counted) summaries_.push_back(e);
    ++counters_.episodes;
    ++finished_here_;
  }
}

absl::Status OnPolicyLoop::Checkpoint() {
  if (!writer()) return absl::OkStatus();
  nlohmann::json state = nlohmann::json::object();
  if (curriculum_) state["curriculum"] = nlohmann::json::parse(curriculum_->SaveState());
  agent_.set_trainer_state(state.dump());
  CheckpointCounters c = counters_;
  c.wall_s = counters_.wall_s + Elapsed();
  return WriteCheckpoint(config_, spec_, agent_, empty_replay_, c);
}

absl::Status OnPolicyLoop::AlignRanks() {
  if (!ranks()) return absl::OkStatus();
  ASSIGN_OR_RETURN(const std::vector<uint64_t> drifted, agent_.AlignParameters());
  if (drifted.empty() || !writer()) return absl::OkStatus();
  std::string digests;
  for (size_t r = 0; r < drifted.size(); ++r) {
    absl::StrAppend(&digests, r == 0 ? "" : ", ", "rank ", r, " ", absl::Hex(drifted[r]));
  }
  std::fprintf(stderr,
               "warning: the ranks' parameters drifted apart at %lld env-steps (digests: %s); "
               "every rank goes on from rank 0's (docs/distributed.md#drift)\n",
               static_cast<long long>(counters_.env_steps), digests.c_str());
  std::fflush(stderr);
  return absl::OkStatus();
}

absl::Status OnPolicyLoop::KeepBestLevel() {
  if (!curriculum_ || finetune() || !writer()) return absl::OkStatus();
  const Curriculum& c = curriculum_->curriculum();
  const int level = c.level(), successes = c.window_successes();
  if (c.window_size() < c.config().window || successes == 0) return absl::OkStatus();
  if (level < best_level_.level ||
      (level == best_level_.level && successes <= best_level_.successes)) {
    return absl::OkStatus();
  }
  best_level_ = {level, successes};
  CheckpointCounters at = counters_;
  at.wall_s = counters_.wall_s + Elapsed();
  return WriteActorsFolder(config_, spec_, agent_, at, "best-level",
                           {{"curriculum_level", level},
                            {"level_window_successes", successes},
                            {"level_window", c.window_size()}});
}

absl::Status OnPolicyLoop::Evaluate() {
  if (eval_env_ == nullptr || !writer()) return absl::OkStatus();
  struct Deterministic : sim::Policy {
    MappoAgent* agent;
    void Act(const sim::BatchStep& s, std::vector<float>* a) override {
      agent->Act(s.observation, static_cast<int>(s.episode.size()), true, a);
    }
  } policy;
  policy.agent = &agent_;
  ASSIGN_OR_RETURN(auto results, sim::RunEpisodes(eval_env_, &policy, config_.eval_episodes));
  const auto s = sim::Summarize(results);
  evals_->Row(EvalRow(counters_.episodes, s.success, s.mean_steps, s.mean_reward_per_step));
  if (s.success.successes > 0 && s.success.rate > best_milestone_) {
    best_milestone_ = s.success.rate;
    CheckpointCounters c = counters_;
    c.wall_s = counters_.wall_s + Elapsed();
    RETURN_IF_ERROR(WriteBestActors(config_, spec_, agent_, c, best_milestone_));
  }
  if (config_.progress) {
    std::fprintf(stderr,
                 "  eval after %lld env-steps (%d episodes): full-task success %.1f %% (%d/%d), "
                 "mean steps %.0f\n",
                 static_cast<long long>(counters_.env_steps), counters_.episodes,
                 100 * s.success.rate, s.success.successes, s.success.trials, s.mean_steps);
  }
  return absl::OkStatus();
}

void OnPolicyLoop::PrintProgress(bool force) {
  const auto now = Clock::now();
  if (!config_.progress || (!force && now - last_progress_ <= std::chrono::seconds(10))) return;
  last_progress_ = now;
  const double rate = (counters_.env_steps - start_env_steps_) / std::max(1e-9, Elapsed());
  double eta =
      std::max<int64_t>(0, config_.mappo.env_steps - counters_.env_steps) / std::max(1e-9, rate);
  if (config_.max_wall_s > 0) eta = std::min(eta, std::max(0.0, config_.max_wall_s - Elapsed()));
  const int recent_successes = static_cast<int>(std::count(recent_.begin(), recent_.end(), 1));
  std::string line = absl::StrFormat(
      "  %.2f M / %.2f M env-steps | episode %d | success(last %d%s) %d | reward/step %.3f | "
      "entropy %.2f | kl %.4f | %.0f steps/s",
      counters_.env_steps / 1e6, config_.mappo.env_steps / 1e6, counters_.episodes,
      static_cast<int>(recent_.size()), curriculum_ ? " at the level" : "", recent_successes,
      recent_reward_, stats_.entropy, stats_.approx_kl, rate);
  if (curriculum_) {
    absl::StrAppend(&line, curriculum_->ProgressSuffix());
  }
  if (iterations_ > 0) {
    absl::StrAppendFormat(&line, " | rollout %.0f ms + update %.0f ms",
                          1e3 * collect_s_ / iterations_, 1e3 * learn_s_ / iterations_);
  }
  absl::StrAppend(&line, " | ETA ", FormatDuration(eta));
  std::fprintf(stderr, "%s\n", line.c_str());
}

}  // namespace

absl::StatusOr<TrainResult> TrainOnPolicy(sim::BatchedEnv* env, sim::BatchedEnv* eval_env,
                                          const TrainConfig& config) {
  RETURN_IF_ERROR(config.Validate());
  if (!IsOnPolicy(config.algorithm)) {
    return absl::InvalidArgumentError(absl::StrCat("algo: ", AlgorithmName(config.algorithm),
                                                   " is not an on-policy learner (mappo)"));
  }
  OnPolicyLoop loop(env, eval_env, config);
  return loop.Run();
}

absl::StatusOr<TrainResult> FinetuneOnPolicy(sim::BatchedEnv* env, const std::string& checkpoint,
                                             int episodes, const TrainConfig& config) {
  if (episodes < 1) return absl::InvalidArgumentError("episodes: must be at least 1");
  TrainConfig tc = config;
  tc.curriculum = nullptr;  // the full task
  if (tc.collective != nullptr && tc.collective->distributed()) {
    return absl::InvalidArgumentError("--workers: fine-tuning runs on one rank");
  }
  RETURN_IF_ERROR(tc.Validate());
  ASSIGN_OR_RETURN(std::string ckpt, LatestCheckpoint(checkpoint));
  OnPolicyLoop loop(env, nullptr, tc, ckpt, episodes);
  return loop.Run();
}

}  // namespace auvhunt::learner
