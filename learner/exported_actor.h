// Trained actors as a deployment loads them: plain float32 weights
// (actors.bin) and a description (actors.json) in a folder, evaluated with
// Eigen, no torch and no trainer. Deterministic actions: tanh of the mean.
//
// actors.bin holds, for layers l1 (D → hidden), l2 (hidden → hidden),
// l3 (hidden → 6: 3 means, 3 log-stds): weight [E][in][out] then bias
// [E][out], where E = num_hunters, or 1 when the actor is shared.
#ifndef AUVHUNT_LEARNER_EXPORTED_ACTOR_H_
#define AUVHUNT_LEARNER_EXPORTED_ACTOR_H_

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/env_config.h"
#include "sim/policy.h"

namespace auvhunt::learner {

// What a checkpoint says about the environment it was trained in.
struct ActorInfo {
  std::string algorithm;  // sac, sac-oracle, ...
  std::string scenario;
  int num_hunters = 0;
  int obs_dim = 0;
  int hidden = 0;
  int members = 0;  // E
  std::vector<std::string> observation_names;
  int latency = 0;
  int update_period = 1;
  double loss_probability = 0.0;  // lossy channel (0 in checkpoints from before it)
  int extra_latency_max = 0;
  std::string reward;
  bool relative_bearing = false;
  std::string predictor = "hold";  // the observation's predictor slot in training
};

// Writes actors.json describing `info` into `dir`.
absl::Status WriteActorInfo(const std::string& dir, const ActorInfo& info);

class ExportedActor {
 public:
  // Loads dir/actors.json and dir/actors.bin. NOT_FOUND / INVALID_ARGUMENT.
  static absl::StatusOr<ExportedActor> Load(const std::string& dir);

  const ActorInfo& info() const { return info_; }

  // OK when `spec` matches what the actors were trained on; otherwise
  // INVALID_ARGUMENT naming the first mismatch.
  absl::Status CheckCompatible(const sim::EnvSpec& spec) const;

  // Actions [N][H][3] for observations [N][H][D].
  void Act(const std::vector<float>& obs, int num_envs, std::vector<float>* actions) const;

 private:
  struct Layer {
    std::vector<Eigen::MatrixXf> weight;  // per member: [out][in] (transposed for speed)
    std::vector<Eigen::VectorXf> bias;
  };
  ActorInfo info_;
  Layer layers_[3];
};

// sim::Policy over an exported actor.
class LearnedPolicy : public sim::Policy {
 public:
  explicit LearnedPolicy(ExportedActor actor) : actor_(std::move(actor)) {}
  void Act(const sim::BatchStep& step, std::vector<float>* actions) override {
    actor_.Act(step.observation, static_cast<int>(step.episode.size()), actions);
  }

 private:
  ExportedActor actor_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_EXPORTED_ACTOR_H_
