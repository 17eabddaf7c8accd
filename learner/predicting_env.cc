#include "learner/predicting_env.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/angles.h"
#include "common/status_macros.h"

namespace auvhunt::learner {
namespace {

constexpr int kStateSize = 7;  // x, y, z, ψ, u, w, r per hunter in the global state

sim::VehicleState StateAt(const float* global, int hunter) {
  const float* s = global + hunter * kStateSize;
  sim::VehicleState v;
  v.position = sim::Vec3(s[0], s[1], s[2]);
  v.heading = s[3];
  v.u = s[4];
  v.w = s[5];
  v.r = s[6];
  return v;
}

}  // namespace

struct PredictingEnv::EnvState {
  int t = 0;  // steps into the episode
  int64_t episode = -1;
  std::vector<std::vector<sim::VehicleState>> history;      // [t][hunter] true states
  std::vector<std::unique_ptr<StatePredictor>> predictors;  // per mate
  std::vector<int> delivered;  // per mate: newest step delivered to its predictor
};

PredictingEnv::PredictingEnv(sim::BatchedEnv* inner, std::string predictor,
                             const geometry::Box& volume, bool relative_bearing,
                             const sim::DelayConfig& delay)
    : inner_(inner),
      predictor_name_(std::move(predictor)),
      volume_(volume),
      relative_bearing_(relative_bearing),
      delay_(delay) {}

PredictingEnv::~PredictingEnv() = default;

absl::StatusOr<std::unique_ptr<PredictingEnv>> PredictingEnv::Create(
    sim::BatchedEnv* inner, const std::string& predictor, const geometry::Box& volume,
    bool relative_bearing, const sim::DelayConfig& delay) {
  RETURN_IF_ERROR(MakePredictor(predictor).status());
  std::unique_ptr<PredictingEnv> env(
      new PredictingEnv(inner, predictor, volume, relative_bearing, delay));
  const int h = inner->spec().num_hunters;
  for (int k = 0; k < inner->num_envs(); ++k) {
    auto state = std::make_unique<EnvState>();
    for (int j = 0; j < h; ++j) state->predictors.push_back(*MakePredictor(predictor));
    state->delivered.assign(h, -1);
    env->envs_.push_back(std::move(state));
  }
  return env;
}

absl::Status PredictingEnv::CheckGlobal(const sim::BatchStep& step) const {
  const size_t need = static_cast<size_t>(num_envs()) * spec().global_state_size();
  if (step.global_state.size() < need) {
    return absl::FailedPreconditionError(
        "predictor: the environment must report the global state (BatchConfig.global_state)");
  }
  return absl::OkStatus();
}

void PredictingEnv::StartEpisode(int k, const float* global) {
  EnvState& e = *envs_[k];
  e.t = 0;
  e.history.clear();
  for (auto& p : e.predictors) p->Reset();
  std::fill(e.delivered.begin(), e.delivered.end(), -1);
  Record(k, global);
}

void PredictingEnv::Record(int k, const float* global) {
  EnvState& e = *envs_[k];
  const int h = spec().num_hunters;
  std::vector<sim::VehicleState> states(h);
  for (int j = 0; j < h; ++j) states[j] = StateAt(global, j);
  e.history.push_back(std::move(states));
}

void PredictingEnv::Rewrite(int k, float* obs) {
  EnvState& e = *envs_[k];
  const int h = spec().num_hunters, d = spec().observation_size();
  const int t = static_cast<int>(e.history.size()) - 1;
  const sim::Vec3 size = volume_.Size();
  const double horizontal = std::max(size.x(), size.y()), vertical = size.z();
  // Deliver each mate's packets sent on the update grid up to the newest
  // one the delay has brought (the same for every observer), then predict.
  const int sent = sim::ObservedStep(delay_, t);
  std::vector<sim::Vec3> estimate(h);
  for (int j = 0; j < h; ++j) {
    if (sent < e.delivered[j]) {
      // The warm-up's true states are over: the view falls back to the
      // packets the delay delivers, as the episode's observation does.
      e.predictors[j]->Reset();
      e.delivered[j] = -1;
    }
    if (sent > e.delivered[j]) {
      for (int s = e.delivered[j] + 1; s <= sent; ++s) {
        if (s == sent || s % delay_.update_period == 0) {
          e.predictors[j]->Receive(Packet{s, e.history[s][j]});
        }
      }
      e.delivered[j] = sent;
    }
    estimate[j] = e.predictors[j]->Predict(t, e.history[t][j]).position;
  }
  for (int i = 0; i < h; ++i) {
    float* o = obs + static_cast<size_t>(i) * d;
    const sim::VehicleState& self = e.history[t][i];
    auto write = [&](int n, const sim::Vec3& target) {
      const sim::Vec3 dv = target - self.position;
      double phi = std::atan2(dv.y(), dv.x());
      if (relative_bearing_) phi = WrapAngle(phi - self.heading);
      o[n] = static_cast<float>(phi / kPi);
      o[n + 1] = static_cast<float>(std::hypot(dv.x(), dv.y()) / horizontal);
      o[n + 2] = static_cast<float>(dv.z() / vertical);
    };
    sim::Vec3 centroid = self.position;
    for (int slot = 1; slot < h; ++slot) {
      const int j = (i + slot) % h;
      write(7 + 3 * (slot - 1), estimate[j]);
      centroid += estimate[j];
    }
    write(7 + 3 * h, centroid / h);  // after the mates and the evader
  }
}

absl::Status PredictingEnv::Reset(sim::BatchStep* out) {
  RETURN_IF_ERROR(inner_->Reset(out));
  RETURN_IF_ERROR(CheckGlobal(*out));
  const int h = spec().num_hunters, d = spec().observation_size(), g = spec().global_state_size();
  for (int k = 0; k < num_envs(); ++k) {
    StartEpisode(k, out->global_state.data() + static_cast<size_t>(k) * g);
    envs_[k]->episode = out->episode[k];
    Rewrite(k, out->observation.data() + static_cast<size_t>(k) * h * d);
  }
  return absl::OkStatus();
}

absl::Status PredictingEnv::ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) {
  RETURN_IF_ERROR(inner_->ResetEnvs(envs, out));
  RETURN_IF_ERROR(CheckGlobal(*out));
  const int h = spec().num_hunters, d = spec().observation_size(), g = spec().global_state_size();
  for (int k = 0; k < num_envs(); ++k) {
    if (out->episode[k] != envs_[k]->episode) {
      StartEpisode(k, out->global_state.data() + static_cast<size_t>(k) * g);
      envs_[k]->episode = out->episode[k];
    }
    Rewrite(k, out->observation.data() + static_cast<size_t>(k) * h * d);
  }
  return absl::OkStatus();
}

absl::Status PredictingEnv::Step(const std::vector<float>& actions, sim::BatchStep* out) {
  RETURN_IF_ERROR(inner_->Step(actions, out));
  RETURN_IF_ERROR(CheckGlobal(*out));
  const int h = spec().num_hunters, d = spec().observation_size(), g = spec().global_state_size();
  std::vector<uint8_t> ended(num_envs(), 0);
  for (const auto& e : out->ended) ended[e.env] = 1;
  for (int k = 0; k < num_envs(); ++k) {
    const size_t obs_at = static_cast<size_t>(k) * h * d;
    if (ended[k]) {
      // The ended episode's last observation, then the new episode's first.
      Record(k, out->final_global_state.data() + static_cast<size_t>(k) * g);
      Rewrite(k, out->final_observation.data() + obs_at);
      StartEpisode(k, out->global_state.data() + static_cast<size_t>(k) * g);
      envs_[k]->episode = out->episode[k];
    } else {
      Record(k, out->global_state.data() + static_cast<size_t>(k) * g);
    }
    Rewrite(k, out->observation.data() + obs_at);
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
