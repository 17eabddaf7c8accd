// Measures state predictors on recorded episodes: position error (m) against
// the information's age, and time per prediction.
#ifndef AUVHUNT_LEARNER_PREDICTOR_EVAL_H_
#define AUVHUNT_LEARNER_PREDICTOR_EVAL_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/box.h"
#include "learner/group_predictor.h"
#include "sim/delay.h"
#include "sim/local_batched_env.h"

namespace auvhunt::learner {

// One predictor's figures over the replayed episodes.
struct PredictorReport {
  std::string name;
  std::map<int, double> mean_error_by_age;  // age (steps) → mean position error (m)
  std::map<int, int> samples_by_age;        // age (steps) → predictions made at it
  double mean_error = 0.0;                  // over every prediction with age ≥ 1
  double microseconds_per_prediction = 0.0;
  double acceptance = -1.0;  // share of accepted predictions (ssig); −1 = always answers
  int train_steps = 0;       // learned predictors: minibatches before measuring
};

// Replays every recorded episode's acoustic channel `delay` as the episode
// saw it (sim::AcousticLinks seeded with the episode's seed, so the episodes
// must have been recorded under `delay`) and compares each step's prediction
// with the true position. On a lossy channel (loss_probability,
// extra_latency_max) every link (receiver, sender) has its own ages and is
// replayed; on a uniform one all links of a sender are alike and it is
// replayed once. From step L on (before, the warm-up rule shows states no
// packet brought), a link's predictor receives each newer packet the link
// holds, then predicts. INVALID_ARGUMENT naming the field for a bad `delay`
// or an unknown predictor name.
absl::StatusOr<std::vector<PredictorReport>> EvaluatePredictors(
    const std::vector<sim::RecordedEpisode>& episodes, const sim::DelayConfig& delay,
    const std::vector<std::string>& names, double dt = 1.0);

// A learned group predictor (ssig, mlp; update period 1): fed every pair of
// consecutive group states of the `training` episodes, trained for
// `train_steps` minibatches, then measured on `episodes` as above — the
// prediction for step t comes from the pair (t − L − 1, t − L), horizon L.
// Its time per prediction is the batched Predict call's per row. It predicts
// the whole group from one delay: INVALID_ARGUMENT naming the field for an
// update period other than 1 or a lossy channel.
absl::StatusOr<PredictorReport> EvaluateGroupPredictor(
    const std::vector<sim::RecordedEpisode>& training,
    const std::vector<sim::RecordedEpisode>& episodes, const sim::DelayConfig& delay,
    const geometry::Box& volume, const GroupPredictorConfig& config, int train_steps);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PREDICTOR_EVAL_H_
