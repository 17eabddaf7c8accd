// Small libtorch helpers shared by the learned predictors: seeded layers,
// minibatches of pairs and their checkpoint files. Includes torch: only
// learner/*.cc may include this header.
#ifndef AUVHUNT_LEARNER_TORCH_LAYERS_H_
#define AUVHUNT_LEARNER_TORCH_LAYERS_H_

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "learner/group_pair_buffer.h"

namespace auvhunt::learner {

// A linear layer initialised as torch's default (uniform ±1/√fan_in), drawn
// from `rng` rather than torch's global generator.
torch::nn::Linear SeededLinear(int in, int out, at::Generator rng);

// `batch` stored pairs drawn uniformly with replacement (one randint from
// `rng`): states and next states, each [batch][state_dim].
std::pair<torch::Tensor, torch::Tensor> SamplePairs(const GroupPairBuffer& pairs, int64_t batch,
                                                    at::Generator rng);

// Parameter names and shapes of a module, in registration order.
using ParameterShapeList = std::vector<std::pair<std::string, std::vector<int64_t>>>;
ParameterShapeList ParameterShapes(const torch::nn::Module& net);

// OK when `net` still has the shapes `before` (torch::load silently resizes
// parameters to what a file holds); else INVALID_ARGUMENT naming `file`, the
// first parameter that differs and `sizes_hint` (the config fields that set
// the sizes).
absl::Status SameShapes(const std::string& file, const ParameterShapeList& before,
                        const torch::nn::Module& net, const std::string& sizes_hint);

// The parts of a learned predictor that its checkpoint holds, each in a file
// DIR/NAME_STEM: every network and optimiser (STEM.pt), the generator
// (rng.pt), the stored pairs (pairs.bin) and the step counter (counters.pt).
// Pointers to the model's own members; none may be null.
struct ModuleFiles {
  std::vector<std::pair<std::string, torch::nn::Sequential>> nets;
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> optimizers;
  at::Generator* rng = nullptr;
  GroupPairBuffer* pairs = nullptr;
  int64_t* train_steps = nullptr;
};

// Writes every part of `files` into folder `dir` under names starting with
// `name` + "_" (e.g. "mlp"), the counter last: a folder without it is not a
// finished checkpoint. INTERNAL naming `dir`, `name` and the cause when a
// write fails.
absl::Status SaveModules(const std::string& dir, const std::string& name, const ModuleFiles& files);

// Reads what SaveModules wrote into `files`, whose networks must have the
// sizes the config sets: INVALID_ARGUMENT naming the file and `sizes_hint`
// (the config fields that set the sizes) when a saved parameter has another
// shape, or naming `dir` and `name` when a file is missing or unreadable.
// The pairs are read only when their file exists (exported results leave
// them out). On an error `files` may hold part of the checkpoint: load into
// a fresh model and keep it only on success.
absl::Status LoadModules(const std::string& dir, const std::string& name,
                         const std::string& sizes_hint, const ModuleFiles& files);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TORCH_LAYERS_H_
