// Small libtorch helpers shared by the learned predictors. Includes torch:
// only learner/*.cc may include this header.
#ifndef AUVHUNT_LEARNER_TORCH_LAYERS_H_
#define AUVHUNT_LEARNER_TORCH_LAYERS_H_

#include <torch/torch.h>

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

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TORCH_LAYERS_H_
