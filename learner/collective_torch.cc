#include "learner/collective_torch.h"

#include "common/status_macros.h"

namespace auvhunt::learner {

absl::Status AllReduceMeanGradients(Collective* collective,
                                    const std::vector<torch::Tensor>& parameters) {
  if (collective == nullptr || !collective->distributed()) return absl::OkStatus();
  std::vector<torch::Tensor> grads;
  for (const auto& p : parameters) {
    grads.push_back(p.grad().defined() ? p.grad().reshape({-1}) : torch::zeros({p.numel()}));
  }
  auto flat = torch::cat(grads).contiguous();
  RETURN_IF_ERROR(collective->AllReduceSum(flat.data_ptr<float>(), flat.numel()));
  flat.div_(collective->world_size());
  torch::NoGradGuard no_grad;
  int64_t at = 0;
  for (const auto& p : parameters) {
    const auto mean = flat.slice(0, at, at + p.numel()).view_as(p);
    if (p.grad().defined()) {
      p.mutable_grad().copy_(mean);
    } else {
      p.mutable_grad() = mean.clone();
    }
    at += p.numel();
  }
  return absl::OkStatus();
}

absl::Status BroadcastTensors(Collective* collective, const std::vector<torch::Tensor>& tensors) {
  if (collective == nullptr || !collective->distributed()) return absl::OkStatus();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (const auto& t : tensors) parts.push_back(t.detach().reshape({-1}).to(torch::kFloat32));
  auto flat = torch::cat(parts).contiguous();
  RETURN_IF_ERROR(collective->Broadcast(flat.data_ptr<float>(), flat.numel()));
  int64_t at = 0;
  for (const auto& t : tensors) {
    t.copy_(flat.slice(0, at, at + t.numel()).view_as(t));
    at += t.numel();
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
