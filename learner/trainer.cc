#include "learner/trainer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"
#include "learner/checkpoint.h"
#include "learner/curriculum_run.h"
#include "learner/demo_file.h"
#include "learner/minibatch.h"
#include "learner/replay_buffer.h"
#include "learner/team_agent.h"
#include "learner/team_agent_factory.h"
#include "learner/train_log.h"

namespace auvhunt::learner {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// One training (or fine-tuning) session: the agent, its replay and
// counters, and the loop that steps the env, learns, evaluates, logs and
// checkpoints.
class TrainingLoop {
 public:
  TrainingLoop(sim::BatchedEnv* env, sim::BatchedEnv* eval_env, const TrainConfig& config,
               bool finetune)
      : env_(env),
        eval_env_(eval_env),
        config_(config),
        spec_(env->spec()),
        finetune_(finetune),
        agent_(MakeTeamAgent(config.algorithm, spec_.num_hunters, spec_.observation_size(),
                             config.sac, config.maddpg, config.seed,
                             sim::ObservationCodec(spec_).central_state_size())),
        buffer_(config.replay_capacity, spec_.num_hunters, spec_.observation_size(),
                spec_.global_state_size(),
                /*labelled=*/config.dagger.active() && config.dagger.sac),
        sampler_(spec_, NeedsCentralState(config.sac.critic),
                 finetune ? DemoConfig{} : config.demos),
        rng_(config.seed ^ 0x9e3779b97f4a7c15ULL),
        dagger_(config.dagger.active()),
        imitate_(dagger_ && !config.dagger.sac),
        jump_start_(finetune ? JumpStartConfig{} : config.jump_start, env->num_envs()),
        term_sums_(env->num_envs(), spec_.num_hunters) {
    // Fine-tuning is on the full task (docs/model.md#evaluation-protocols).
    if (config.curriculum != nullptr && !finetune) {
      curriculum_ = std::make_unique<CurriculumRun>(*config.curriculum, config.seed);
    }
  }

  // Restores from checkpoint folder `from` (empty = a fresh run) and runs
  // until `target` episodes of this session's kind have finished.
  absl::StatusOr<TrainResult> Run(const std::string& from, int target);

 private:
  absl::Status Load(const std::string& from);
  // What a session does before its first step: the checkpoint loaded (or a
  // fresh run id), the actors' input standardised and pretrained on the
  // demos, the logs opened, the curriculum attached.
  absl::Status Prepare(const std::string& from, int target);
  // The session's result, after its last checkpoint.
  TrainResult Result(bool stopped_by_time, bool stopped_by_request);
  // Steps every env once (random actions while warming up) and learns.
  absl::Status Step();
  void RecordEnded();
  absl::Status Checkpoint();
  absl::Status Evaluate();
  void PrintProgress();
  // Seconds since this session started, pretraining included: what the
  // wall-time cap and the run's wall time count.
  double Elapsed() const { return Seconds(session_start_); }
  // Seconds since the episodes started (the rates).
  double LoopElapsed() const { return Seconds(start_); }
  static double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
  }
  // The time left: the recent rate's (the last minute or so of episodes),
  // cut to what is left of the wall-time cap.
  double EtaSeconds();

  sim::BatchedEnv* env_;
  sim::BatchedEnv* eval_env_;
  const TrainConfig& config_;
  const sim::EnvSpec spec_;
  const bool finetune_;
  std::unique_ptr<TeamAgent> agent_;
  ReplayBuffer buffer_;
  MinibatchSampler sampler_;
  CheckpointCounters counters_;
  std::mt19937_64 rng_;
  const bool dagger_;   // the expert labels this session's rows (also when fine-tuning)
  const bool imitate_;  // ... and the actors only imitate (no critics, no warm-up)
  JumpStart jump_start_;
  std::unique_ptr<CurriculumRun> curriculum_;
  bool loaded_ = false;
  int64_t episode_offset_ = 0;  // env numbers restart at 0 after a resume
  int target_ = 0, start_episodes_ = 0, finished_here_ = 0, successes_ = 0;
  double best_milestone_ = -1.0;  // success of the actors in out_dir/best
  int64_t start_env_steps_ = 0;
  std::unique_ptr<CsvLog> metrics_, evals_;
  sim::BatchStep step_, next_;
  std::vector<float> actions_;
  std::vector<float> labels_;  // DAgger: the expert's actions on step_
  EpisodeTermSums term_sums_;
  TransitionBatch batch_;
  UpdateStats stats_;
  std::deque<int> recent_;  // last 100 outcomes (1 = capture)
  double recent_reward_ = 0.0;
  std::vector<sim::EpisodeSummary> summaries_;
  Clock::time_point session_start_ = Clock::now(), start_, last_progress_;
  // The ETA's rate: episodes finished since this mark.
  Clock::time_point eta_mark_;
  int eta_mark_done_ = 0;
};

absl::Status TrainingLoop::Load(const std::string& from) {
  if (from.empty()) return absl::OkStatus();
  RETURN_IF_ERROR(CheckSameSetup(from, config_, spec_));
  RETURN_IF_ERROR(agent_->Load(from));
  if (config_.group_predictor != nullptr) RETURN_IF_ERROR(config_.group_predictor->Load(from));
  loaded_ = true;
  if (finetune_) return absl::OkStatus();
  RETURN_IF_ERROR(CheckSameDemos(from, config_));
  RETURN_IF_ERROR(buffer_.Load(from + "/replay.bin"));
  ASSIGN_OR_RETURN(counters_, ReadCounters(from));
  RETURN_IF_ERROR(RestoreCurriculum(from, counters_.curriculum, curriculum_.get()));
  std::fprintf(stderr, "resumed from %s (episode %d%s)\n", fs::path(from).filename().c_str(),
               counters_.episodes,
               curriculum_ ? absl::StrCat(", level ", curriculum_->level()).c_str() : "");
  std::istringstream rs(counters_.rng);
  if (!(rs >> rng_)) return absl::InvalidArgumentError(absl::StrCat(from, ": bad rng state"));
  if (counters_.guide_handover >= 0) {
    jump_start_.Restore(counters_.guide_handover, counters_.guide_window);
  }
  return absl::OkStatus();
}

absl::Status TrainingLoop::Prepare(const std::string& from, int target) {
  std::error_code ec;
  fs::create_directories(config_.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(config_.out_dir, ": ", ec.message()));
  RETURN_IF_ERROR(Load(from));
  if (!loaded_ && !finetune_) counters_.run_id = NewRunId();
  if (config_.actor_input_norm && !loaded_ && !finetune_) {
    if (!config_.demos.active()) {
      return absl::InvalidArgumentError(
          "--actor-input-norm: needs --demos (the standardisation is the demos' moments)");
    }
    std::vector<float> mean, std, scale;
    config_.demos.rows->ObservationMoments(&mean, &std);
    for (float s : std) scale.push_back(1.0f / std::max(s, kMinInputStd));
    agent_->SetActorInput(mean, scale);
  }
  if (!loaded_ && !finetune_) {
    Pretrain(config_.demos, config_.sac.batch_size, &sampler_, agent_.get(), &rng_,
             !config_.progress);
  }
  start_episodes_ = counters_.episodes;
  start_env_steps_ = counters_.env_steps;
  target_ = target - (finetune_ ? 0 : start_episodes_);
  episode_offset_ = counters_.next_episode;
  const fs::path out(config_.out_dir);
  KeptRows metrics_rows;  // the episodes before the checkpoint
  if (loaded_ && !finetune_) metrics_rows.max_rows = start_episodes_;
  ASSIGN_OR_RETURN(metrics_,
                   CsvLog::Open((out / (finetune_ ? "finetune.csv" : "metrics.csv")).string(),
                                MetricsHeader(curriculum_ != nullptr), metrics_rows));
  KeptRows eval_rows;  // the evaluations made up to the checkpoint
  if (loaded_ || finetune_) eval_rows.max_rows = std::numeric_limits<int64_t>::max();
  if (!finetune_) eval_rows.max_first_column = start_episodes_;
  ASSIGN_OR_RETURN(evals_, CsvLog::Open((out / "eval.csv").string(), EvalHeader(), eval_rows));
  if (!finetune_) {
    if (!loaded_) fs::remove_all(out / "best", ec);  // an earlier run's
    best_milestone_ = loaded_ ? BestMilestoneSuccess(config_.out_dir) : -1.0;
  }
  if (curriculum_) RETURN_IF_ERROR(curriculum_->Attach(env_));
  return env_->Reset(&step_);
}

absl::StatusOr<TrainResult> TrainingLoop::Run(const std::string& from, int target) {
  RETURN_IF_ERROR(Prepare(from, target));
  start_ = last_progress_ = eta_mark_ = Clock::now();
  auto next_at = [&](int every) {
    return every > 0 ? (counters_.episodes / every + 1) * every : -1;
  };
  int next_eval = next_at(config_.eval_every), next_ckpt = next_at(config_.checkpoint_every);
  bool stopped_by_time = false, stopped_by_request = false;
  while (finished_here_ < target_) {
    RETURN_IF_ERROR(Step());
    if (next_eval > 0 && counters_.episodes >= next_eval) {
      RETURN_IF_ERROR(Evaluate());
      next_eval += config_.eval_every;
    }
    if (next_ckpt > 0 && counters_.episodes >= next_ckpt) {
      RETURN_IF_ERROR(Checkpoint());
      next_ckpt += config_.checkpoint_every;
    }
    PrintProgress();
    if (config_.max_wall_s > 0 && Elapsed() > config_.max_wall_s) {
      stopped_by_time = true;
      break;
    }
    if (config_.stop_requested && config_.stop_requested()) {
      stopped_by_request = true;
      break;
    }
  }
  RETURN_IF_ERROR(Checkpoint());
  if (finetune_) {
    // The team fine-tuning ends with, as an actors folder (`eval --checkpoint
    // FINETUNE_DIR/actors`).
    CheckpointCounters c = counters_;
    c.wall_s = counters_.wall_s + Elapsed();
    RETURN_IF_ERROR(WriteActorsFolder(
        config_, spec_, *agent_, c, "actors",
        {{"finetuned_on", config_.scenario}, {"finetune_episodes", finished_here_}}));
  }
  return Result(stopped_by_time, stopped_by_request);
}

TrainResult TrainingLoop::Result(bool stopped_by_time, bool stopped_by_request) {
  TrainResult result;
  result.episodes = counters_.episodes;
  result.env_steps = counters_.env_steps;
  result.updates = agent_->num_updates();
  result.first_success_episode = counters_.first_success;
  result.success = sim::WilsonInterval(successes_, finished_here_);
  result.wall_s = Elapsed();
  result.total_wall_s = counters_.wall_s + result.wall_s;
  result.finished = !stopped_by_time && !stopped_by_request;
  result.stop_requested = stopped_by_request;
  result.guide_handover = jump_start_.active() ? jump_start_.handover() : -1;
  result.summaries = std::move(summaries_);
  return result;
}

absl::Status TrainingLoop::Step() {
  const int n = env_->num_envs(), h = spec_.num_hunters;
  if (!finetune_ && !imitate_ && !loaded_ && counters_.env_steps < config_.warmup_steps) {
    actions_.resize(static_cast<size_t>(n) * h * 3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (auto& a : actions_) a = u(rng_);
  } else {
    agent_->Act(step_.observation, n, /*deterministic=*/false, &actions_);
  }
  jump_start_.Apply(step_, &actions_);
  if (dagger_) DaggerLabels(config_.dagger, step_, &labels_);
  RETURN_IF_ERROR(env_->Step(actions_, &next_));
  jump_start_.Advance(next_);
  if (imitate_) {
    buffer_.Add(step_, labels_, next_);
  } else {
    buffer_.Add(step_, actions_, next_, dagger_ ? &labels_ : nullptr);
  }
  counters_.env_steps += n;
  term_sums_.Add(next_);
  RecordEnded();
  // A resumed run restarts the episodes in progress, from the oldest.
  counters_.next_episode =
      *std::min_element(next_.episode.begin(), next_.episode.end()) + episode_offset_;
  if (imitate_) {
    counters_.updates_due += n * config_.updates_per_step;
    while (counters_.updates_due >= 1.0 && sampler_.Ready(buffer_, config_.sac.batch_size)) {
      sampler_.Sample(buffer_, config_.sac.batch_size, &rng_, &batch_);
      stats_.actor_loss = config_.dagger.squared_error ? agent_->ImitationUpdate(batch_)
                                                       : agent_->LikelihoodUpdate(batch_);
      counters_.updates_due -= 1.0;
    }
  } else if (counters_.env_steps >= config_.warmup_steps || loaded_ || finetune_) {
    counters_.updates_due += n * config_.updates_per_step;
    UpdateOptions options;
    options.bc_weight = finetune_ ? 0.0 : config_.demos.BcWeightAt(counters_.episodes);
    while (counters_.updates_due >= 1.0 && sampler_.Ready(buffer_, config_.sac.batch_size)) {
      sampler_.Sample(buffer_, config_.sac.batch_size, &rng_, &batch_);
      stats_ = agent_->Update(batch_, options);
      counters_.updates_due -= 1.0;
    }
  }
  std::swap(step_, next_);
  return absl::OkStatus();
}

void TrainingLoop::RecordEnded() {
  for (const auto& e : next_.ended) {
    const bool captured = e.outcome == sim::Outcome::kCapture;
    // Only the scenario's own rule counts as a success; a curriculum's
    // easier levels are counted by their ladder.
    CurriculumOutcome at{-1, true, false};
    if (curriculum_) {
      at = curriculum_->Record(e.episode, captured, counters_.episodes + 1, counters_.env_steps);
    }
    if (captured && at.task && counters_.first_success < 0) {
      counters_.first_success = counters_.episodes;
    }
    successes_ += captured && at.task;
    if (at.promoted) {
      recent_.clear();
    } else if (!curriculum_ || at.level == curriculum_->level()) {
      recent_.push_back(captured);
      if (recent_.size() > 100) recent_.pop_front();
    }
    recent_reward_ = 0.99 * recent_reward_ + 0.01 * e.mean_reward_per_step;

    EpisodeRow row;
    row.index = counters_.episodes;
    row.seed_episode = e.episode + episode_offset_;
    row.summary = &e;
    row.term_sums = term_sums_.of(e.env);
    row.env_steps = counters_.env_steps;
    row.updates = agent_->num_updates();
    row.stats = stats_;
    row.wall_s = counters_.wall_s + Elapsed();
    row.level = at.level;
    row.level_capture = captured && !at.task;
    metrics_->Row(MetricsRow(row));
    term_sums_.Clear(e.env);
    summaries_.push_back(e);
    ++counters_.episodes;
    ++finished_here_;
  }
}

absl::Status TrainingLoop::Checkpoint() {
  if (finetune_) return absl::OkStatus();
  std::ostringstream rs;
  rs << rng_;
  counters_.rng = rs.str();
  counters_.guide_handover = jump_start_.active() ? jump_start_.handover() : -1;
  counters_.guide_window = jump_start_.SaveWindow();
  if (curriculum_) counters_.curriculum = curriculum_->SaveState();
  CheckpointCounters c = counters_;
  c.wall_s = counters_.wall_s + Elapsed();
  return WriteCheckpoint(config_, spec_, *agent_, buffer_, c);
}

absl::Status TrainingLoop::Evaluate() {
  if (eval_env_ == nullptr) return absl::OkStatus();
  struct Deterministic : sim::Policy {
    TeamAgent* agent;
    void Act(const sim::BatchStep& s, std::vector<float>* a) override {
      agent->Act(s.observation, static_cast<int>(s.episode.size()), true, a);
    }
  } policy;
  policy.agent = agent_.get();
  ASSIGN_OR_RETURN(auto results, sim::RunEpisodes(eval_env_, &policy, config_.eval_episodes));
  const auto s = sim::Summarize(results);
  evals_->Row(EvalRow(counters_.episodes, s.success, s.mean_steps, s.mean_reward_per_step));
  if (!finetune_ && s.success.successes > 0 && s.success.rate > best_milestone_) {
    best_milestone_ = s.success.rate;
    CheckpointCounters c = counters_;
    c.wall_s = counters_.wall_s + Elapsed();
    RETURN_IF_ERROR(WriteBestActors(config_, spec_, *agent_, c, best_milestone_));
  }
  if (config_.progress) {
    std::fprintf(stderr, "  eval after %d episodes: success %.0f %% (%d/%d), mean steps %.0f\n",
                 counters_.episodes, 100 * s.success.rate, s.success.successes, s.success.trials,
                 s.mean_steps);
  }
  return absl::OkStatus();
}

double TrainingLoop::EtaSeconds() {
  const auto now = Clock::now();
  const double since_mark = std::chrono::duration<double>(now - eta_mark_).count();
  const int done_since = finished_here_ - eta_mark_done_;
  const double per_episode = done_since > 0 && since_mark >= 10 ? since_mark / done_since
                             : finished_here_ > 0               ? LoopElapsed() / finished_here_
                                                                : 0.0;
  if (since_mark >= 60) {
    eta_mark_ = now;
    eta_mark_done_ = finished_here_;
  }
  return learner::EtaSeconds(per_episode, target_ - finished_here_, config_.max_wall_s, Elapsed());
}

void TrainingLoop::PrintProgress() {
  const auto now = Clock::now();
  if (!config_.progress || now - last_progress_ <= std::chrono::seconds(10)) return;
  last_progress_ = now;
  ProgressInfo p;
  p.episodes = counters_.episodes;
  p.target = finetune_ ? target_ : config_.episodes;
  p.env_steps = counters_.env_steps;
  p.updates = agent_->num_updates();
  p.recent = static_cast<int>(recent_.size());
  p.recent_successes = static_cast<int>(std::count(recent_.begin(), recent_.end(), 1));
  p.reward_per_step = recent_reward_;
  p.alpha = stats_.alpha;
  if (LearnerOf(config_.algorithm) == Learner::kMaddpg) p.alpha_name = "noise";
  // Imitation trains no temperature, and none is known before an update.
  if (imitate_ || (p.updates == 0 && p.alpha_name == "alpha")) p.alpha_name = "";
  p.steps_per_s = (counters_.env_steps - start_env_steps_) / std::max(1e-9, LoopElapsed());
  p.eta_s = EtaSeconds();
  p.guide_handover = jump_start_.active() ? jump_start_.handover() : -1;
  if (curriculum_) p.curriculum = curriculum_->ProgressSuffix();
  std::fprintf(stderr, "%s\n", ProgressLine(p).c_str());
}

}  // namespace

absl::StatusOr<TrainResult> Train(sim::BatchedEnv* env, sim::BatchedEnv* eval_env,
                                  const TrainConfig& config) {
  RETURN_IF_ERROR(config.Validate());
  RETURN_IF_ERROR(config.jump_start.Validate(env->spec().max_steps));
  std::string load_from;
  if (config.resume) {
    auto latest = LatestCheckpoint(config.out_dir);
    if (latest.ok()) {
      load_from = *latest;
    } else if (latest.status().code() != absl::StatusCode::kNotFound) {
      return latest.status();
    }
  }
  TrainingLoop loop(env, eval_env, config, /*finetune=*/false);
  return loop.Run(load_from, config.episodes);
}

absl::StatusOr<TrainResult> Finetune(sim::BatchedEnv* env, const std::string& checkpoint,
                                     int episodes, const TrainConfig& config) {
  if (IsOnPolicy(config.algorithm)) return FinetuneOnPolicy(env, checkpoint, episodes, config);
  RETURN_IF_ERROR(config.Validate());
  if (!config.dagger.expert_name.empty() && !config.dagger.active()) {
    return absl::InvalidArgumentError(
        absl::StrCat("finetune: ", checkpoint, " learned by DAgger on ", config.dagger.expert_name,
                     "; that expert must label the fine-tuning episodes (its critics were never "
                     "trained)"));
  }
  ASSIGN_OR_RETURN(std::string ckpt, LatestCheckpoint(checkpoint));
  TrainingLoop loop(env, nullptr, config, /*finetune=*/true);
  return loop.Run(ckpt, episodes);
}

}  // namespace auvhunt::learner
