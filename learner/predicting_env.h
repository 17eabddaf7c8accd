// The predictor slot between the world and the policy
// (docs/model.md#the-predictor-slot): a BatchedEnv that wraps another and
// rewrites each hunter's view of its collaborators (and their centroid) with a
// StatePredictor's estimate of where they are now, from the packets the delay
// has delivered. The packets are the true states of the steps the information
// ages name, read from the global state the wrapped env reports (it must report
// it). Rewards, flags and the global state pass through unchanged.
//
// The per-mate predictors run one instance per link (observer, mate), fed
// the packets the information ages say that link holds, so a lossy channel
// (DelayConfig.loss_probability, extra_latency_max) is followed link by link.
// The learned predictors (`ssig`, `mlp`) predict the whole group at once: one
// prediction per env per step from the newest received pair of group
// states, shared by every observer (they need a uniform, lossless delay). While learning,
// the env feeds them the pairs that have arrived (both steps at most t − L)
// and runs their training minibatches.
#ifndef AUVHUNT_LEARNER_PREDICTING_ENV_H_
#define AUVHUNT_LEARNER_PREDICTING_ENV_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/group_predictor.h"
#include "learner/predictors.h"
#include "sim/batched_env.h"
#include "sim/observation_codec.h"

namespace auvhunt::learner {

// How a learned group predictor takes part in a PredictingEnv.
struct GroupPredictorUse {
  std::shared_ptr<GroupPredictor> model;  // may be shared by a training and an eval env
  bool learn = true;                      // feed arrived pairs and train; false = frozen
  int train_steps_per_step = 1;           // minibatch updates per Step of the batch
};

// Counters of what the predictor slot did.
struct PredictionStats {
  int64_t predictions = 0;  // (env, step) predictions of a learned predictor
  int64_t accepted = 0;     // of which accepted (the rest fell back to hold)
  int64_t pairs_added = 0;  // training pairs fed to the learned predictor
  // The smallest t − (step of a fed pair's newer state) over all fed pairs:
  // the information age of the freshest training data (≥ L by design).
  int min_pair_age = 1 << 30;
  // Collaborator position error (m) of the estimates the policy saw, over
  // every (env, step, observer-independent mate) with information age ≥ 1.
  double position_error_sum = 0.0;
  int64_t position_error_count = 0;
  double acceptance() const { return predictions > 0 ? double(accepted) / predictions : 0.0; }
  double mean_position_error() const {
    return position_error_count > 0 ? position_error_sum / position_error_count : 0.0;
  }
};

class PredictingEnv : public sim::BatchedEnv {
 public:
  // `inner` must outlive this; its spec gives the volume, the observation
  // variant and the channel. INVALID_ARGUMENT for an unknown predictor, for
  // `ssig` or `mlp` without `group.model` (or with a model of another state
  // size), and for a learned predictor with an update period other than 1
  // or a lossy channel.
  static absl::StatusOr<std::unique_ptr<PredictingEnv>> Create(sim::BatchedEnv* inner,
                                                               const std::string& predictor,
                                                               GroupPredictorUse group = {});

  // True for the names that need a GroupPredictor (ssig, mlp).
  static bool IsLearned(const std::string& predictor);

  // The slot a checkpoint's actors were trained with: for ssig and mlp the
  // model (default sizes, state_dim 7·hunters) is loaded from `checkpoint`,
  // frozen unless `learn`.
  static absl::StatusOr<std::unique_ptr<PredictingEnv>> ForCheckpoint(sim::BatchedEnv* inner,
                                                                      const std::string& predictor,
                                                                      const std::string& checkpoint,
                                                                      bool learn = false);

  // The learned predictor, if any (null for the per-mate ones).
  const std::shared_ptr<GroupPredictor>& model() const { return group_.model; }

  ~PredictingEnv() override;

  const sim::EnvSpec& spec() const override { return inner_->spec(); }
  int num_envs() const override { return inner_->num_envs(); }
  absl::Status Reset(sim::BatchStep* out) override;
  absl::Status ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) override;
  absl::Status Step(const std::vector<float>& actions, sim::BatchStep* out) override;
  absl::Status SetDifficultyChooser(sim::DifficultyChooser chooser) override {
    return inner_->SetDifficultyChooser(std::move(chooser));
  }

  const PredictionStats& stats() const { return stats_; }
  // Stops (or resumes) feeding and training the learned predictor.
  void set_learning(bool learn) { group_.learn = learn; }

 private:
  struct EnvState;
  PredictingEnv(sim::BatchedEnv* inner, std::string predictor, GroupPredictorUse group);
  // Starts env k's history at the state in `global` and the information
  // `ages` ([H][H − 1]) of a new episode.
  void StartEpisode(int k, const float* global, const float* ages);
  // Appends the step's true states to env k's history; keeps its ages.
  void Record(int k, const float* global, const float* ages);
  // Estimates, for every observer, where each collaborator is at env k's
  // newest recorded step, from the packets that link has delivered
  // (per-link predictors; the steps come from the information ages).
  void EstimatePerMate(int k);
  // The same for envs `ks` with the learned group predictor, in one batch;
  // feeds it the pairs that arrived since the last call when learning.
  void EstimateGroup(const std::vector<int>& ks);
  void Estimate(const std::vector<int>& ks);
  // Rewrites the collaborator fields of env k's observation rows `obs`
  // ([H][D]) from its estimates.
  void Rewrite(int k, float* obs);
  absl::Status CheckGlobal(const sim::BatchStep& step) const;

  sim::BatchedEnv* inner_;
  std::string predictor_name_;
  sim::ObservationCodec codec_;
  std::vector<sim::Vec3> mates_;  // Rewrite's scratch: one observer's estimates, cyclic order
  GroupPredictorUse group_;
  PredictionStats stats_;
  std::vector<std::unique_ptr<EnvState>> envs_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PREDICTING_ENV_H_
