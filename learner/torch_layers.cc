#include "learner/torch_layers.h"

#include <cmath>
#include <exception>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"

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

namespace {

// The message of a torch error without its C++ backtrace.
std::string TorchMessage(const std::exception& e) {
  if (const auto* c10 = dynamic_cast<const c10::Error*>(&e)) return c10->what_without_backtrace();
  return e.what();
}

}  // namespace

absl::Status SaveModules(const std::string& dir, const std::string& name,
                         const ModuleFiles& files) {
  const std::string prefix = dir + "/" + name + "_";
  try {
    for (const auto& [stem, net] : files.nets) torch::save(net, prefix + stem + ".pt");
    for (const auto& [stem, opt] : files.optimizers) torch::save(*opt, prefix + stem + ".pt");
    torch::save(files.rng->get_state(), prefix + "rng.pt");
  } catch (const std::exception& e) {
    return absl::InternalError(
        absl::StrCat(dir, ": saving the ", name, " networks failed: ", TorchMessage(e)));
  }
  RETURN_IF_ERROR(files.pairs->Save(prefix + "pairs.bin"));
  try {
    torch::save(torch::tensor({*files.train_steps}), prefix + "counters.pt");
  } catch (const std::exception& e) {
    return absl::InternalError(
        absl::StrCat(dir, ": saving the ", name, " counters failed: ", TorchMessage(e)));
  }
  return absl::OkStatus();
}

absl::Status LoadModules(const std::string& dir, const std::string& name,
                         const std::string& sizes_hint, const ModuleFiles& files) {
  const std::string prefix = dir + "/" + name + "_";
  try {
    torch::Tensor counters;
    torch::load(counters, prefix + "counters.pt");
    *files.train_steps = counters.item<int64_t>();
    // torch::load resizes parameters to what the file holds: compare shapes.
    for (const auto& [stem, net] : files.nets) {
      const ParameterShapeList before = ParameterShapes(*net);
      torch::nn::Sequential into = net;
      torch::load(into, prefix + stem + ".pt");
      RETURN_IF_ERROR(SameShapes(prefix + stem + ".pt", before, *net, sizes_hint));
    }
    for (const auto& [stem, opt] : files.optimizers) torch::load(*opt, prefix + stem + ".pt");
    torch::Tensor rng_state;
    torch::load(rng_state, prefix + "rng.pt");
    files.rng->set_state(rng_state);
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir, ": loading the ", name,
                     " networks failed (missing or of other sizes?): ", TorchMessage(e)));
  }
  if (std::filesystem::exists(prefix + "pairs.bin")) {
    RETURN_IF_ERROR(files.pairs->Load(prefix + "pairs.bin"));
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
