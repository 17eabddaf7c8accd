#include "learner/curriculum_run.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"

namespace auvhunt::learner {

CurriculumRun::~CurriculumRun() {
  if (attached_ != nullptr) attached_->SetDifficultyChooser(nullptr).IgnoreError();
}

absl::Status CurriculumRun::Attach(sim::BatchedEnv* env) {
  RETURN_IF_ERROR(env->SetDifficultyChooser([this](int64_t episode) {
    const int level = curriculum_.Choose();
    level_of_[episode] = level;
    return curriculum_.difficulty(level);
  }));
  attached_ = env;
  return absl::OkStatus();
}

int CurriculumRun::LevelOf(int64_t env_episode) const {
  auto it = level_of_.find(env_episode);
  return it == level_of_.end() ? curriculum_.level() : it->second;
}

CurriculumOutcome CurriculumRun::Record(int64_t env_episode, bool captured, int finished_episodes,
                                        int64_t env_steps) {
  return RecordAt(TakeLevel(env_episode), captured, finished_episodes, env_steps);
}

int CurriculumRun::TakeLevel(int64_t env_episode) {
  const int level = LevelOf(env_episode);
  level_of_.erase(env_episode);
  return level;
}

CurriculumOutcome CurriculumRun::RecordAt(int level, bool captured, int finished_episodes,
                                          int64_t env_steps) {
  CurriculumOutcome out;
  out.level = level;
  out.task = curriculum_.IsTask(out.level);
  out.promoted = curriculum_.Record(out.level, captured);
  if (out.promoted) {
    std::fprintf(stderr, "  promoted to level %d after %d episodes (%lld env-steps)\n",
                 curriculum_.level(), finished_episodes, static_cast<long long>(env_steps));
  }
  return out;
}

std::string CurriculumRun::ProgressSuffix() const {
  return absl::StrFormat(" | level %d/%d (window %d/%d)", curriculum_.level(), task_level(),
                         curriculum_.window_successes(), curriculum_.window_size());
}

absl::Status RestoreCurriculum(const std::string& from, const std::string& saved,
                               CurriculumRun* run) {
  if (run != nullptr && saved.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(from, ": trained without --curriculum; resume without it"));
  }
  if (run == nullptr && !saved.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(from, ": trained with --curriculum; resume with the same ladder"));
  }
  return run == nullptr ? absl::OkStatus() : run->RestoreState(saved);
}

}  // namespace auvhunt::learner
