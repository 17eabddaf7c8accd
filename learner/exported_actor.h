// Trained actors as a deployment loads them: plain float32 weights
// (actors.bin) and a description (actors.json) in a folder, evaluated with
// Eigen, no torch and no trainer. Deterministic actions: tanh of the mean
// (SAC) or of the action (MADDPG).
//
// actors.bin holds, for layers l1 (D → hidden), l2 (hidden → hidden),
// l3 (hidden → 6: 3 means, 3 log-stds; or hidden → 3 for a deterministic
// actor, actors.json's "outputs"): weight [E][in][out] then bias [E][out],
// where E = num_hunters, or 1 when the actor is shared.
#ifndef AUVHUNT_LEARNER_EXPORTED_ACTOR_H_
#define AUVHUNT_LEARNER_EXPORTED_ACTOR_H_

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/env_config.h"
#include "sim/policy.h"

namespace auvhunt::learner {

inline constexpr char kActorsFormatV1[] = "auvhunt.actors.v1";
inline constexpr char kActorsFormatV2[] = "auvhunt.actors.v2";
inline constexpr char kActorsFormatV3[] = "auvhunt.actors.v3";

// What a checkpoint says about its actors and the environment they were
// trained in.
struct ActorInfo {
  std::string algorithm;  // sac, sac-oracle, ...
  std::string scenario;
  int num_hunters = 0;
  int obs_dim = 0;
  int hidden = 0;
  int members = 0;  // E
  // Outputs of the last layer: 6 (a SAC actor: three means, then three
  // log-stds) or 3 (a deterministic actor: the action before tanh).
  int outputs = 6;
  std::vector<std::string> observation_names;
  std::string predictor = "hold";  // the observation's predictor slot in training
  // The training episodes' configuration (delay, channel, reward,
  // observation variant, vehicle): the spec's in auvhunt.actors.v2 and v3
  // files; in auvhunt.actors.v1 files their fields over today's defaults (a
  // lossless channel where they predate it).
  sim::EpisodeConfig episode;
  // The training environment's whole spec (auvhunt.actors.v2 and v3).
  std::optional<sim::EnvSpec> spec;
  // The file's format name: "auvhunt.actors.v1", "…v2" or "…v3".
  std::string format;
  // Residual actors (docs/model.md#learning-from-the-scripted-hunters): the
  // scripted variant they add to and their scale ("" = plain actors). The
  // actors' observation then ends with the base's actions (sim::ResidualEnv).
  std::string residual_base;
  double residual_scale = 0.0;
  // The training run's description, a runs::RunSpec as JSON
  // (docs/architecture.md#two-descriptions; auvhunt.actors.v3, "" when the
  // run had none or the file predates it), for the record.
  std::string run_spec_json;
};

// Writes actors.json describing `info` into `dir` (auvhunt.actors.v3: the
// network's sizes, the predictor slot and residual base, the environment's
// spec and the run's spec; `info.spec` must be set).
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
