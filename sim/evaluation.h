// Running a policy for a number of episodes on a batched environment, and the
// statistics every method is reported with
// (docs/model.md#capture-rule-and-termination, #evaluation-protocols).
#ifndef AUVHUNT_SIM_EVALUATION_H_
#define AUVHUNT_SIM_EVALUATION_H_

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/batched_env.h"
#include "sim/policy.h"

namespace auvhunt::sim {

// The frozen protocol (docs/model.md#evaluation-protocols): deterministic
// actions, start jitter, and episode e seeded kFrozenSeed + e. Every frozen
// figure uses these episodes.
inline constexpr uint64_t kFrozenSeed = 1000000;

// Called after every batched step with the step's output (for recording or
// progress). May be empty.
using StepObserver = std::function<void(const BatchStep&)>;

// Resets `env` and steps it with `policy` until episodes 0 … count−1 have all
// ended; returns their summaries in episode order. Episodes numbered ≥ count
// that started meanwhile are ignored, so results do not depend on the batch
// size. Errors come from the environment.
absl::StatusOr<std::vector<EpisodeSummary>> RunEpisodes(BatchedEnv* env, Policy* policy, int count,
                                                        const StepObserver& observer = {});

// A proportion with its 95 % Wilson score interval.
struct Proportion {
  int successes = 0;
  int trials = 0;
  double rate = 0.0;
  double low = 0.0;
  double high = 0.0;
};
Proportion WilsonInterval(int successes, int trials, double z = 1.959963984540054);

// The summary table of a set of episodes.
struct EvaluationSummary {
  Proportion success;
  std::array<int, kNumOutcomes> outcome_counts{};
  int min_hunting_steps = 0;               // over captures (0 when none)
  double mean_hunting_steps = 0.0;         // over captures
  double mean_steps_from_detection = 0.0;  // over captures with a detection
  double mean_reward_per_step = 0.0;       // over all episodes
  double mean_steps = 0.0;
};
EvaluationSummary Summarize(const std::vector<EpisodeSummary>& episodes);

// The table as printed by `auvhunt run` and `auvhunt eval`.
std::string FormatSummary(const EvaluationSummary& summary);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_EVALUATION_H_
