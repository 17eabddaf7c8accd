// The predictor slot's rewriting (docs/model.md#the-predictor-slot), apart
// from the env that produced the steps: it keeps each env's history of true
// states (from the global state the steps report) and the information ages
// each link holds, and rewrites each hunter's view of its collaborators with a
// StatePredictor's estimate of where they are now. PredictingEnv applies it to
// a BatchedEnv it wraps; the world service applies it to the steps of a world
// it hosts (config.predictor). Rewards, flags and the global state are left
// as they are.
//
// The per-mate predictors run one instance per link (observer, mate), fed
// the packets the information ages say that link holds, so a lossy channel
// (DelayConfig.loss_probability, extra_latency_max) is followed link by link.
// The learned predictors (`ssig`, `mlp`) predict the whole group at once: one
// prediction per env per step from the newest received pair of group
// states, shared by every observer (they need a uniform, lossless delay). While
// learning, the slot feeds them the pairs that have arrived (both steps at most
// t − L) and runs their training minibatches.
#ifndef AUVHUNT_LEARNER_PREDICTOR_SLOT_H_
#define AUVHUNT_LEARNER_PREDICTOR_SLOT_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/group_predictor.h"
#include "sim/batched_env.h"
#include "sim/observation_codec.h"

namespace auvhunt::learner {

// How a learned group predictor takes part in a predictor slot.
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

// The slot over a batch of `num_envs` envs of one spec. Not thread-safe.
class PredictorSlot {
 public:
  // INVALID_ARGUMENT (naming `predictor`) for an unknown predictor, for
  // `ssig` or `mlp` without `group.model` (or with a model of another state
  // size), and for a learned predictor with an update period other than 1
  // or a lossy channel.
  static absl::StatusOr<std::unique_ptr<PredictorSlot>> Create(const sim::EnvSpec& spec,
                                                               int num_envs,
                                                               const std::string& predictor,
                                                               GroupPredictorUse group = {});

  // True for the names that need a GroupPredictor (ssig, mlp).
  static bool IsLearned(const std::string& predictor);

  ~PredictorSlot();
  PredictorSlot(const PredictorSlot&) = delete;
  PredictorSlot& operator=(const PredictorSlot&) = delete;

  // After envs `envs` started new episodes into `out` (the others went on):
  // their histories start at out's state, and every env's observation is
  // rewritten. FAILED_PRECONDITION when `out` lacks the global state or the
  // information ages.
  absl::Status Started(const std::vector<int>& envs, sim::BatchStep* out);

  // After a step into `out`: the ended episodes' final observations are
  // rewritten; with `auto_reset` their envs start again at out's state (the
  // episode that follows), otherwise they stay ended until Started names
  // them (their observation is the final one, rewritten alike). Then every
  // running env's observation is rewritten, and a learning group predictor
  // trains. FAILED_PRECONDITION as Started.
  absl::Status Stepped(sim::BatchStep* out, bool auto_reset = true);

  // The learned predictor, if any (null for the per-mate ones).
  const std::shared_ptr<GroupPredictor>& model() const { return group_.model; }
  const std::string& predictor() const { return predictor_name_; }
  const PredictionStats& stats() const { return stats_; }
  // Stops (or resumes) feeding and training the learned predictor.
  void set_learning(bool learn) { group_.learn = learn; }

 private:
  struct EnvState;
  PredictorSlot(const sim::EnvSpec& spec, std::string predictor, GroupPredictorUse group);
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

  const sim::EnvSpec spec_;
  const std::string predictor_name_;
  sim::ObservationCodec codec_;
  std::vector<sim::Vec3> mates_;  // Rewrite's scratch: one observer's estimates, cyclic order
  GroupPredictorUse group_;
  PredictionStats stats_;
  std::vector<std::unique_ptr<EnvState>> envs_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PREDICTOR_SLOT_H_
