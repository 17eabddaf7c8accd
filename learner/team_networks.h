// The libtorch networks of a team's actors and critics, shared by SacAgent
// and MaddpgAgent: per-hunter MLPs under a NetworkLayout, the critics' inputs
// (CriticInput, in cyclic order from each hunter), target-network updates and
// the exported actors' file. Includes torch: only learner/*.cc may include
// this header.
#ifndef AUVHUNT_LEARNER_TEAM_NETWORKS_H_
#define AUVHUNT_LEARNER_TEAM_NETWORKS_H_

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "learner/sac_config.h"

namespace auvhunt::learner {

// Linear layers of E members applied at once: x [E, B, in] → [E, B, out].
// Initialised uniform in ±1/√in from `rng`.
struct EnsembleLinearImpl : torch::nn::Module {
  EnsembleLinearImpl(int members, int in, int out, at::Generator rng);
  torch::Tensor forward(const torch::Tensor& x) { return torch::baddbmm(bias, x, weight); }
  torch::Tensor weight, bias;
};
TORCH_MODULE(EnsembleLinear);

// Two hidden ReLU layers and a linear head, for E members; optionally a
// LayerNorm (per-member gain and bias) after each hidden layer.
struct EnsembleMlpImpl : torch::nn::Module {
  EnsembleMlpImpl(int members, int in, int hidden, int out, at::Generator rng,
                  bool layer_norm = false);
  torch::Tensor forward(torch::Tensor x);
  torch::Tensor Normalize(const torch::Tensor& x, int k);
  EnsembleLinear l1, l2, l3;
  bool layer_norm;
  torch::Tensor gain[2], shift[2];
};
TORCH_MODULE(EnsembleMlp);

// Per-hunter networks under a NetworkLayout: x [H, B, in] → [H, B, out].
struct TeamMlpImpl : torch::nn::Module {
  TeamMlpImpl(NetworkLayout layout, int hunters, int in, int hidden, int out, at::Generator rng,
              bool layer_norm = false);
  torch::Tensor forward(const torch::Tensor& x);
  // The member networks: one per hunter (loop), or the one (ensemble, shared).
  std::vector<EnsembleMlp> members() const;
  NetworkLayout layout;
  int hunters;
  EnsembleMlp net{nullptr};
  std::vector<EnsembleMlp> loop;
};
TORCH_MODULE(TeamMlp);

// What every hunter's critic reads, for H hunters with observations of D
// numbers and a global state of C (0 unless NeedsCentralState).
class CriticInputs {
 public:
  CriticInputs(CriticInput kind, int hunters, int obs_dim, int central_dim);
  // Numbers per critic input row.
  int size() const { return size_; }
  // The critics' input [H, B, size()] for observations `obs` [H, B, D], the
  // hunters' own actions `own` [H, B, 3], every hunter's action `others`
  // [B, H, 3] (hunter i's own replaced by own[i]) and the global state
  // `central` [H, B, C] (undefined unless NeedsCentralState).
  torch::Tensor Of(const torch::Tensor& obs, const torch::Tensor& own, const torch::Tensor& others,
                   const torch::Tensor& central) const;

 private:
  // x [B, H, K] → [H, B, H·K], row i listing hunters i, i+1, … (mod H).
  torch::Tensor Cyclic(const torch::Tensor& x) const;
  CriticInput kind_;
  int h_, size_;
  torch::Tensor cyclic_;  // [H, 1, H, 1]: hunter k of row i is (i + k) mod H
};

// The actors' input standardisation: observation number k becomes
// (x_k − shift[k]) · scale[k] before the first layer (identity until set).
struct ActorInput {
  explicit ActorInput(int obs_dim);
  // The standardised input of obs [H, B, D].
  torch::Tensor Apply(const torch::Tensor& obs) const { return (obs - shift) * scale; }
  void Set(const std::vector<float>& mean, const std::vector<float>& factor);
  // Into / from `path` (one [2, 1, D] tensor). Load: INVALID_ARGUMENT naming
  // the file when its size is not the observation's; torch errors propagate
  // as exceptions, like torch::load's.
  void Save(const std::string& path) const;
  absl::Status Load(const std::string& path);
  int obs_dim;
  torch::Tensor shift, scale;  // [1, 1, D]
};

// [B][H][K] numbers as the networks' [H, B, K] tensor (a copy).
torch::Tensor HunterMajor(const std::vector<float>& rows, int64_t b, int64_t h, int64_t k);

// to ← from, parameter by parameter (same shapes).
void CopyParameters(const TeamMlp& from, const TeamMlp& to);
// target ← (1 − τ)·target + τ·net.
void PolyakUpdate(const TeamMlp& net, const TeamMlp& target, double tau);
// Zeroes the last layer of every member (a residual actor's head).
void ZeroHead(const TeamMlp& net);

// Writes `actor` to `path` in exported_actor.h's layout, the input
// standardisation folded into the first layer. INTERNAL naming the path on
// failure.
absl::Status WriteExportedActors(const TeamMlp& actor, const ActorInput& input,
                                 const std::string& path);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TEAM_NETWORKS_H_
