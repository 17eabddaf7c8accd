#include "learner/mlp_predictor.h"

#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "common/status_macros.h"
#include "learner/group_pair_buffer.h"
#include "learner/torch_layers.h"

namespace auvhunt::learner {
namespace {

// The residual MLP(s): state_dim → hidden → hidden → state_dim with ReLU.
// Its last layer starts at zero, so an untrained model predicts `hold`.
torch::nn::Sequential MakeResidualNet(int state_dim, int hidden, at::Generator rng) {
  auto head = SeededLinear(hidden, state_dim, rng);
  {
    torch::NoGradGuard no_grad;
    head->weight.zero_();
    head->bias.zero_();
  }
  return torch::nn::Sequential(SeededLinear(state_dim, hidden, rng), torch::nn::ReLU(),
                               SeededLinear(hidden, hidden, rng), torch::nn::ReLU(), head);
}

// Everything that learns or is saved: the network, its optimiser, the pairs,
// the RNG and the step counter.
struct MlpModel {
  explicit MlpModel(const GroupPredictorConfig& c)
      : rng(at::make_generator<at::CPUGeneratorImpl>(c.seed)),
        net(MakeResidualNet(c.state_dim, c.hidden, rng)),
        opt(net->parameters(), torch::optim::AdamOptions(c.lr)),
        pairs(c.capacity, c.state_dim) {}

  // f(s) = s + MLP(s), one step ahead.
  torch::Tensor Step(const torch::Tensor& s) { return s + net->forward(s); }

  // What a checkpoint holds (files mlp_net.pt, mlp_opt.pt, ...).
  ModuleFiles Files() { return {{{"net", net}}, {{"opt", &opt}}, &rng, &pairs, &train_steps}; }

  at::Generator rng;
  torch::nn::Sequential net;
  torch::optim::Adam opt;
  GroupPairBuffer pairs;
  int64_t train_steps = 0;
};

class MlpPredictor final : public GroupPredictor {
 public:
  explicit MlpPredictor(const GroupPredictorConfig& config)
      : config_(config), model_(std::make_unique<MlpModel>(config)) {}

  const GroupPredictorConfig& config() const override { return config_; }

  void AddPair(const float* state, const float* next_state) override {
    model_->pairs.Add(state, next_state);
  }
  int64_t num_pairs() const override { return model_->pairs.total_added(); }
  int64_t num_train_steps() const override { return model_->train_steps; }

  GroupTrainStats TrainStep() override;
  void Predict(const float* state, const float* next_state, int count, int horizon, float* out,
               uint8_t* accepted) override;
  absl::Status Save(const std::string& dir) const override;
  absl::Status Load(const std::string& dir) override;

 private:
  GroupPredictorConfig config_;
  std::unique_ptr<MlpModel> model_;
};

GroupTrainStats MlpPredictor::TrainStep() {
  MlpModel& m = *model_;
  const int64_t b = config_.batch_size;
  if (m.pairs.size() < b) return {};
  const auto [s, s_next] = SamplePairs(m.pairs, b, m.rng);
  const auto loss = torch::mse_loss(m.Step(s), s_next);
  m.opt.zero_grad();
  loss.backward();
  m.opt.step();
  ++m.train_steps;
  GroupTrainStats stats;
  stats.generator_loss = loss.item<double>();
  return stats;
}

void MlpPredictor::Predict(const float* /*state*/, const float* next_state, int count, int horizon,
                           float* out, uint8_t* accepted) {
  const int64_t n = count, d = config_.state_dim;
  if (count <= 0) return;
  std::memset(accepted, 1, n);
  if (horizon <= 0) {
    std::memcpy(out, next_state, n * d * sizeof(float));
    return;
  }
  torch::NoGradGuard no_grad;
  auto x = torch::from_blob(const_cast<float*>(next_state), {n, d});
  for (int step = 0; step < horizon; ++step) x = model_->Step(x);
  x = x.contiguous();
  std::memcpy(out, x.data_ptr<float>(), n * d * sizeof(float));
}

absl::Status MlpPredictor::Save(const std::string& dir) const {
  return SaveModules(dir, "mlp", model_->Files());
}

absl::Status MlpPredictor::Load(const std::string& dir) {
  // Into a fresh model, swapped in only when everything matched.
  auto fresh = std::make_unique<MlpModel>(config_);
  RETURN_IF_ERROR(LoadModules(dir, "mlp", "hidden or state_dim", fresh->Files()));
  model_ = std::move(fresh);
  return absl::OkStatus();
}

}  // namespace

std::unique_ptr<GroupPredictor> MakeMlpPredictor(const GroupPredictorConfig& config) {
  return std::make_unique<MlpPredictor>(config);
}

}  // namespace auvhunt::learner
