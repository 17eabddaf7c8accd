#include "learner/torch_layers.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace auvhunt::learner {

torch::nn::Linear SeededLinear(int in, int out, at::Generator rng) {
  torch::nn::Linear layer(in, out);
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  layer->weight.uniform_(-bound, bound, rng);
  layer->bias.uniform_(-bound, bound, rng);
  return layer;
}

std::pair<torch::Tensor, torch::Tensor> SamplePairs(const GroupPairBuffer& pairs, int64_t batch,
                                                    at::Generator rng) {
  const int64_t n = pairs.size(), d = pairs.state_dim();
  const auto idx = torch::randint(n, {batch}, rng, torch::kLong);
  auto rows = [&](const float* data) {
    return torch::from_blob(const_cast<float*>(data), {n, d}).index_select(0, idx);
  };
  return {rows(pairs.states()), rows(pairs.next_states())};
}

ParameterShapeList ParameterShapes(const torch::nn::Module& net) {
  ParameterShapeList out;
  for (const auto& p : net.named_parameters()) out.emplace_back(p.key(), p.value().sizes().vec());
  return out;
}

absl::Status SameShapes(const std::string& file, const ParameterShapeList& before,
                        const torch::nn::Module& net, const std::string& sizes_hint) {
  const ParameterShapeList after = ParameterShapes(net);
  for (size_t i = 0; i < before.size() && i < after.size(); ++i) {
    if (before[i] != after[i]) {
      return absl::InvalidArgumentError(
          absl::StrCat(file, ": saved ", after[i].first, " is [",
                       absl::StrJoin(after[i].second, ", "), "], the config needs [",
                       absl::StrJoin(before[i].second, ", "), "] (", sizes_hint, " differ)"));
    }
  }
  if (before.size() != after.size()) {
    return absl::InvalidArgumentError(absl::StrCat(file, ": another number of layers"));
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
