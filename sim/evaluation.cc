#include "sim/evaluation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"

namespace auvhunt::sim {

absl::StatusOr<std::vector<EpisodeSummary>> RunEpisodes(BatchedEnv* env, Policy* policy, int count,
                                                        const StepObserver& observer) {
  if (count < 0) return absl::InvalidArgumentError("episodes: must be >= 0");
  std::vector<EpisodeSummary> results(count);
  std::vector<uint8_t> have(count, 0);
  int remaining = count;
  BatchStep step;
  RETURN_IF_ERROR(env->Reset(&step));
  std::vector<float> actions;
  while (remaining > 0) {
    policy->Act(step, &actions);
    RETURN_IF_ERROR(env->Step(actions, &step));
    for (const auto& e : step.ended) {
      if (e.episode < count && !have[e.episode]) {
        have[e.episode] = 1;
        results[e.episode] = e;
        --remaining;
      }
    }
    if (observer) observer(step);
  }
  return results;
}

Proportion WilsonInterval(int successes, int trials, double z) {
  Proportion p;
  p.successes = successes;
  p.trials = trials;
  if (trials == 0) return p;
  const double n = trials;
  const double phat = successes / n;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double center = (phat + z2 / (2 * n)) / denom;
  const double half = z * std::sqrt(phat * (1 - phat) / n + z2 / (4 * n * n)) / denom;
  p.rate = phat;
  p.low = std::max(0.0, center - half);
  p.high = std::min(1.0, center + half);
  return p;
}

EvaluationSummary Summarize(const std::vector<EpisodeSummary>& episodes) {
  EvaluationSummary s;
  int captures = 0, detected = 0;
  double steps_sum = 0, detect_sum = 0, reward_sum = 0, all_steps = 0;
  for (const auto& e : episodes) {
    s.outcome_counts[static_cast<int>(e.outcome)]++;
    reward_sum += e.mean_reward_per_step;
    all_steps += e.steps;
    if (e.outcome != Outcome::kCapture) continue;
    ++captures;
    steps_sum += e.steps;
    s.min_hunting_steps = captures == 1 ? e.steps : std::min(s.min_hunting_steps, e.steps);
    if (e.first_detection_step >= 0) {
      ++detected;
      detect_sum += e.steps - e.first_detection_step;
    }
  }
  s.success = WilsonInterval(captures, static_cast<int>(episodes.size()));
  if (captures > 0) s.mean_hunting_steps = steps_sum / captures;
  if (detected > 0) s.mean_steps_from_detection = detect_sum / detected;
  if (!episodes.empty()) {
    s.mean_reward_per_step = reward_sum / episodes.size();
    s.mean_steps = all_steps / episodes.size();
  }
  return s;
}

std::string FormatSummary(const EvaluationSummary& s) {
  std::string out;
  absl::StrAppendFormat(&out, "episodes            %d\n", s.success.trials);
  absl::StrAppendFormat(&out, "success             %.1f %%  (95%% CI %.1f–%.1f %%, %d of %d)\n",
                        100 * s.success.rate, 100 * s.success.low, 100 * s.success.high,
                        s.success.successes, s.success.trials);
  for (int o = 1; o < kNumOutcomes; ++o) {
    absl::StrAppendFormat(&out, "  %-18s %d\n", OutcomeName(static_cast<Outcome>(o)),
                          s.outcome_counts[o]);
  }
  if (s.success.successes > 0) {
    absl::StrAppendFormat(&out, "hunting steps       min %d, mean %.1f (from detection %.1f)\n",
                          s.min_hunting_steps, s.mean_hunting_steps, s.mean_steps_from_detection);
  } else {
    absl::StrAppend(&out, "hunting steps       - (no capture)\n");
  }
  absl::StrAppendFormat(&out, "mean steps          %.1f\n", s.mean_steps);
  absl::StrAppendFormat(&out, "mean reward/step    %.3f\n", s.mean_reward_per_step);
  return out;
}

}  // namespace auvhunt::sim
