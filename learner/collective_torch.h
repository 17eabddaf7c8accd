// The tensor operations of data-parallel training (docs/distributed.md), for
// the learner's libtorch files only: gradients averaged over the ranks and
// parameters broadcast from rank 0, each as one flat buffer.
#ifndef AUVHUNT_LEARNER_COLLECTIVE_TORCH_H_
#define AUVHUNT_LEARNER_COLLECTIVE_TORCH_H_

#include <torch/torch.h>

#include <vector>

#include "absl/status/status.h"
#include "learner/collective.h"

namespace auvhunt::learner {

// Replaces every parameter's gradient by its mean over the ranks (one
// all-reduce of their concatenation). Parameters without a gradient count
// as zeros.
absl::Status AllReduceMeanGradients(Collective* collective,
                                    const std::vector<torch::Tensor>& parameters);

// Gives every rank rank 0's values of `tensors` (one broadcast).
absl::Status BroadcastTensors(Collective* collective, const std::vector<torch::Tensor>& tensors);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_COLLECTIVE_TORCH_H_
