#include "sim/local_batched_env.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"

namespace auvhunt::sim {

// BatchConfig is declared in sim/batched_env.h.
absl::StatusOr<std::unique_ptr<LocalBatchedEnv>> LocalBatchedEnv::Create(
    std::shared_ptr<const geometry::World> world, const BatchConfig& config) {
  if (world == nullptr) return absl::InvalidArgumentError("world: must not be null");
  return Create(std::vector<std::shared_ptr<const geometry::World>>{std::move(world)}, config);
}

absl::StatusOr<std::unique_ptr<LocalBatchedEnv>> LocalBatchedEnv::Create(
    std::vector<std::shared_ptr<const geometry::World>> worlds, const BatchConfig& config) {
  if (worlds.empty()) return absl::InvalidArgumentError("worlds: at least one is required");
  for (size_t k = 0; k < worlds.size(); ++k) {
    if (worlds[k] == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("worlds[", k, "]: must not be null"));
    }
    const geometry::Layout& first = worlds[0]->layout();
    const geometry::Layout& layout = worlds[k]->layout();
    if (layout.hunters.size() != first.hunters.size() || layout.max_steps != first.max_steps ||
        layout.volume.min != first.volume.min || layout.volume.max != first.volume.max) {
      return absl::InvalidArgumentError(
          absl::StrCat("worlds[", k, "]: ", layout.name,
                       " differs from the first world's hunter count, max_steps or volume"));
    }
  }
  RETURN_IF_ERROR(config.Validate());
  return std::unique_ptr<LocalBatchedEnv>(new LocalBatchedEnv(std::move(worlds), config));
}

LocalBatchedEnv::LocalBatchedEnv(std::vector<std::shared_ptr<const geometry::World>> worlds,
                                 const BatchConfig& config)
    : worlds_(std::move(worlds)), config_(config), pool_(config.num_threads) {
  for (int k = 0; k < config.num_envs; ++k) {
    episodes_.push_back(std::make_unique<Episode>(worlds_.front(), config.episode));
    episodes_.back()->set_record(config.keep_trajectories > 0);
  }
  spec_ = episodes_.front()->spec();
  episode_numbers_.assign(config.num_envs, 0);
  difficulties_.assign(config.num_envs, Difficulty{});
  steps_.resize(config.num_envs);
}

absl::Status LocalBatchedEnv::SetDifficultyChooser(DifficultyChooser chooser) {
  difficulty_chooser_ = std::move(chooser);
  return absl::OkStatus();
}

void LocalBatchedEnv::NumberEpisode(int env, int64_t number) {
  episode_numbers_[env] = number;
  difficulties_[env] = difficulty_chooser_ ? difficulty_chooser_(number) : Difficulty{};
}

void LocalBatchedEnv::PrepareOutput(BatchStep* out) const {
  const EnvSpec& s = spec();
  const size_t n = episodes_.size();
  const size_t h = s.num_hunters;
  const size_t d = s.observation_size();
  const size_t g = config_.global_state ? s.global_state_size() : 0;
  out->observation.assign(n * h * d, 0.0f);
  out->reward.assign(n * h, 0.0f);
  out->reward_terms.assign(n * h * kNumRewardTerms, 0.0f);
  out->terminated.assign(n, 0);
  out->truncated.assign(n, 0);
  out->outcome.assign(n, Outcome::kNone);
  out->final_observation.assign(n * h * d, 0.0f);
  out->global_state.assign(n * g, 0.0f);
  out->final_global_state.assign(n * g, 0.0f);
  out->information_age.assign(n * h * (h - 1), 0.0f);
  out->final_information_age.assign(n * h * (h - 1), 0.0f);
  out->episode.assign(n, 0);
  out->ended.clear();
}

void LocalBatchedEnv::StartEpisode(int env, int64_t number) {
  episode_numbers_[env] = number;
  const auto& world =
      worlds_[static_cast<uint64_t>(number * config_.seed_stride + config_.layout_offset) %
              worlds_.size()];
  if (episodes_[env]->world() != world) {
    episodes_[env] = std::make_unique<Episode>(world, config_.episode);
    episodes_[env]->set_record(config_.keep_trajectories > 0);
  }
  episodes_[env]->set_difficulty(difficulties_[env]);
  episodes_[env]->Reset(config_.seed + static_cast<uint64_t>(number * config_.seed_stride));
}

void LocalBatchedEnv::WriteEnv(int env, BatchStep* out) const {
  const EnvSpec& s = spec();
  const size_t h = s.num_hunters;
  const size_t d = s.observation_size();
  const Episode& e = *episodes_[env];
  e.WriteObservation(out->observation.data() + env * h * d);
  if (config_.global_state) {
    e.WriteGlobalState(out->global_state.data() + env * s.global_state_size());
  }
  e.WriteInformationAges(out->information_age.data() + env * h * (h - 1));
  out->episode[env] = episode_numbers_[env];
}

absl::Status LocalBatchedEnv::Reset(BatchStep* out) {
  next_episode_ = 0;
  for (int k = 0; k < num_envs(); ++k) NumberEpisode(k, next_episode_++);
  PrepareOutput(out);
  pool_.ParallelFor(num_envs(), [&](int k) {
    StartEpisode(k, episode_numbers_[k]);
    WriteEnv(k, out);
  });
  return absl::OkStatus();
}

absl::Status LocalBatchedEnv::CheckEnvs(const std::vector<int>& envs) const {
  std::vector<uint8_t> chosen(num_envs(), 0);
  for (size_t i = 0; i < envs.size(); ++i) {
    const int k = envs[i];
    if (k < 0 || k >= num_envs()) {
      return absl::InvalidArgumentError(
          absl::StrCat("envs[", i, "]: index ", k, " out of range [0, ", num_envs(), ")"));
    }
    if (chosen[k]) {
      return absl::InvalidArgumentError(absl::StrCat("envs[", i, "]: index ", k, " repeated"));
    }
    chosen[k] = 1;
  }
  return absl::OkStatus();
}

absl::Status LocalBatchedEnv::ResetEnvs(const std::vector<int>& envs, BatchStep* out) {
  RETURN_IF_ERROR(CheckEnvs(envs));
  PrepareOutput(out);
  for (int k : envs) {
    NumberEpisode(k, next_episode_++);
    StartEpisode(k, episode_numbers_[k]);
  }
  for (int k = 0; k < num_envs(); ++k) WriteEnv(k, out);
  return absl::OkStatus();
}

size_t LocalBatchedEnv::recording_bytes_bound() const {
  if (config_.keep_trajectories == 0) return 0;
  // A frame, its hunters' states, sonar readings, information ages and reward
  // terms, and the allocations around those four vectors; a running
  // episode's frame vector may hold twice its frames while it grows.
  constexpr size_t kAllocationBytes = 32;
  const size_t hunters = static_cast<size_t>(spec_.num_hunters);
  const size_t frame = sizeof(TrajectoryFrame) + 4 * kAllocationBytes +
                       hunters * (sizeof(VehicleState) + sizeof(geometry::SonarReading)) +
                       hunters * (hunters - 1 + kNumRewardTerms) * sizeof(float);
  const size_t frames = static_cast<size_t>(spec_.max_steps) + 1;
  return (2 * static_cast<size_t>(num_envs()) + static_cast<size_t>(config_.keep_trajectories)) *
         frames * frame;
}

absl::Status LocalBatchedEnv::ResetEnvsAs(const std::vector<int>& envs,
                                          const std::vector<int64_t>& numbers, BatchStep* out) {
  RETURN_IF_ERROR(CheckEnvs(envs));
  if (numbers.size() != envs.size()) {
    return absl::InvalidArgumentError(absl::StrCat("episodes: expected ", envs.size(),
                                                   " numbers (one per env), got ", numbers.size()));
  }
  for (size_t i = 0; i < numbers.size(); ++i) {
    if (numbers[i] < 0 || numbers[i] > kMaxEpisodeNumber) {
      return absl::InvalidArgumentError(absl::StrCat("episodes[", i, "]: must be in [0, 2^53]"));
    }
  }
  PrepareOutput(out);
  for (size_t i = 0; i < envs.size(); ++i) {
    NumberEpisode(envs[i], numbers[i]);
    StartEpisode(envs[i], numbers[i]);
    next_episode_ = std::max(next_episode_, numbers[i] + 1);
  }
  for (int k = 0; k < num_envs(); ++k) WriteEnv(k, out);
  return absl::OkStatus();
}

absl::Status LocalBatchedEnv::Step(const std::vector<float>& actions, BatchStep* out) {
  return StepImpl(actions, /*auto_reset=*/true, out);
}

absl::Status LocalBatchedEnv::StepWithoutReset(const std::vector<float>& actions, BatchStep* out) {
  return StepImpl(actions, /*auto_reset=*/false, out);
}

absl::Status LocalBatchedEnv::StepImpl(const std::vector<float>& actions, bool auto_reset,
                                       BatchStep* out) {
  const EnvSpec& s = spec();
  const size_t h = s.num_hunters;
  const size_t expected = episodes_.size() * h * 3;
  if (actions.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("actions: expected ", expected, " numbers (",
                                                   num_envs(), " envs × ", h, " hunters × 3), got ",
                                                   actions.size()));
  }
  for (size_t i = 0; i < actions.size(); ++i) {
    if (!std::isfinite(actions[i])) {
      const size_t env = i / (h * 3), hunter = (i / 3) % h, comp = i % 3;
      return absl::InvalidArgumentError(absl::StrCat("actions[", env, "][", hunter, "][", comp,
                                                     "]: must be finite, got ", actions[i]));
    }
  }
  for (int k = 0; k < num_envs(); ++k) {
    if (episodes_[k]->done()) {
      return absl::FailedPreconditionError(
          absl::StrCat("envs[", k, "]: its episode has ended; reset it before stepping"));
    }
  }
  PrepareOutput(out);
  const size_t d = s.observation_size();
  const size_t g = config_.global_state ? s.global_state_size() : 0;
  pool_.ParallelFor(num_envs(), [&](int k) {
    Episode& e = *episodes_[k];
    EpisodeStep& st = steps_[k];
    e.Step(actions.data() + k * h * 3, &st);
    std::copy(st.reward.begin(), st.reward.end(), out->reward.begin() + k * h);
    std::copy(st.reward_terms.begin(), st.reward_terms.end(),
              out->reward_terms.begin() + k * h * kNumRewardTerms);
    out->terminated[k] = st.terminated;
    out->truncated[k] = st.truncated;
    out->outcome[k] = st.outcome;
    if (e.done()) {
      e.WriteObservation(out->final_observation.data() + k * h * d);
      if (g > 0) e.WriteGlobalState(out->final_global_state.data() + k * g);
      e.WriteInformationAges(out->final_information_age.data() + k * h * (h - 1));
    }
    WriteEnv(k, out);
  });
  // Ended episodes: summaries, recordings, and restarts numbered in env order.
  for (int k = 0; k < num_envs(); ++k) {
    Episode& e = *episodes_[k];
    if (!e.done()) continue;
    EpisodeSummary sum;
    sum.env = k;
    sum.episode = episode_numbers_[k];
    sum.seed = e.seed();
    sum.outcome = e.outcome();
    sum.steps = e.t();
    sum.first_detection_step = e.first_detection_step();
    double total = 0.0;
    for (double r : e.returns()) total += r;
    sum.mean_return = total / e.returns().size();
    sum.mean_reward_per_step = sum.mean_return / std::max(1, e.t());
    out->ended.push_back(sum);
    if (config_.keep_trajectories > 0) {
      recorded_.push_back(RecordedEpisode{sum, e.trajectory(), e.world()});
      while (static_cast<int>(recorded_.size()) > config_.keep_trajectories) recorded_.pop_front();
    }
    if (auto_reset) NumberEpisode(k, next_episode_++);
  }
  if (auto_reset && !out->ended.empty()) {
    pool_.ParallelFor(static_cast<int>(out->ended.size()), [&](int i) {
      const int k = out->ended[i].env;
      StartEpisode(k, episode_numbers_[k]);
      WriteEnv(k, out);
    });
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::sim
