#include "learner/predictor_slot.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/group_state.h"
#include "learner/predictors.h"

namespace auvhunt::learner {
struct PredictorSlot::EnvState {
  std::vector<std::vector<sim::VehicleState>> history;  // [t][hunter] true states
  std::vector<float> ages;  // [observer][slot] information ages at the newest recorded step
  // Per link observer · H + mate (the diagonal unused):
  std::vector<std::unique_ptr<StatePredictor>> predictors;
  std::vector<int> delivered;       // newest step delivered to the link's predictor
  std::vector<sim::Vec3> estimate;  // at the newest recorded step
  int fed = 0;                      // learned predictor: newest step whose pair was fed
  // The step the link's newest received packet carries.
  int Seen(int observer, int mate, int h) const {
    const int slot = (mate - observer + h) % h;  // 1 … H − 1
    return static_cast<int>(history.size()) - 1 -
           static_cast<int>(ages[static_cast<size_t>(observer) * (h - 1) + slot - 1]);
  }
};

PredictorSlot::PredictorSlot(const sim::EnvSpec& spec, std::string predictor,
                             GroupPredictorUse group)
    : spec_(spec), predictor_name_(std::move(predictor)), codec_(spec), group_(std::move(group)) {}

PredictorSlot::~PredictorSlot() = default;

bool PredictorSlot::IsLearned(const std::string& predictor) {
  return predictor == "ssig" || predictor == "mlp";
}

absl::StatusOr<std::unique_ptr<PredictorSlot>> PredictorSlot::Create(const sim::EnvSpec& spec,
                                                                     int num_envs,
                                                                     const std::string& predictor,
                                                                     GroupPredictorUse group) {
  const int h = spec.num_hunters;
  const sim::DelayConfig& delay = spec.episode.delay;
  const bool learned = IsLearned(predictor);
  if (learned) {
    if (group.model == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("predictor: ", predictor, " needs its model (GroupPredictorUse.model)"));
    }
    if (group.model->config().kind != predictor) {
      return absl::InvalidArgumentError(absl::StrCat(
          "predictor: the model is ", group.model->config().kind, ", not ", predictor));
    }
    if (group.model->config().state_dim != kGroupNumbersPerHunter * h) {
      return absl::InvalidArgumentError(absl::StrCat("predictor: the model's state_dim is ",
                                                     group.model->config().state_dim, " but ", h,
                                                     " hunters need ", kGroupNumbersPerHunter * h));
    }
    if (delay.update_period != 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("predictor: ", predictor, " needs update_period 1 (consecutive packets)"));
    }
    if (!sim::IsUniform(delay)) {
      return absl::InvalidArgumentError(
          absl::StrCat("predictor: ", predictor,
                       " predicts the whole group from one delay and needs a lossless channel "
                       "(loss_probability 0, extra_latency_max 0)"));
    }
  } else {
    RETURN_IF_ERROR(MakePredictor(predictor).status());
  }
  std::unique_ptr<PredictorSlot> slot(new PredictorSlot(spec, predictor, std::move(group)));
  for (int k = 0; k < num_envs; ++k) {
    auto state = std::make_unique<EnvState>();
    if (!learned) {
      for (int link = 0; link < h * h; ++link) {
        state->predictors.push_back(*MakePredictor(predictor));
      }
    }
    state->delivered.assign(h * h, -1);
    state->estimate.assign(h * h, sim::Vec3::Zero());
    slot->envs_.push_back(std::move(state));
  }
  return slot;
}

absl::Status PredictorSlot::CheckGlobal(const sim::BatchStep& step) const {
  const size_t need =
      static_cast<size_t>(static_cast<int>(envs_.size())) * spec_.global_state_size();
  if (step.global_state.size() < need) {
    return absl::FailedPreconditionError(
        "predictor: the environment must report the global state (BatchConfig.global_state)");
  }
  const int h = spec_.num_hunters;
  const size_t links = static_cast<size_t>(static_cast<int>(envs_.size())) * h * (h - 1);
  if (step.information_age.size() < links || step.final_information_age.size() < links) {
    return absl::FailedPreconditionError(
        "predictor: the environment must report the information ages (information_age, "
        "final_information_age)");
  }
  return absl::OkStatus();
}

void PredictorSlot::StartEpisode(int k, const float* global, const float* ages) {
  EnvState& e = *envs_[k];
  e.history.clear();
  for (auto& p : e.predictors) p->Reset();
  std::fill(e.delivered.begin(), e.delivered.end(), -1);
  e.fed = 0;
  Record(k, global, ages);
}

void PredictorSlot::Record(int k, const float* global, const float* ages) {
  EnvState& e = *envs_[k];
  const int h = spec_.num_hunters;
  std::vector<sim::VehicleState> states(h);
  for (int j = 0; j < h; ++j) states[j] = codec_.HunterFromGlobal(global, j);
  e.history.push_back(std::move(states));
  e.ages.assign(ages, ages + h * (h - 1));
}

void PredictorSlot::EstimatePerMate(int k) {
  EnvState& e = *envs_[k];
  const int h = spec_.num_hunters;
  const int t = static_cast<int>(e.history.size()) - 1;
  // Each link's predictor receives the newest packet the link has brought
  // (the step the information age names), then predicts to now.
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j < h; ++j) {
      if (j == i) continue;
      const int link = i * h + j, seen = e.Seen(i, j, h);
      if (seen < e.delivered[link]) {
        // The warm-up's true states are over: the view falls back to the
        // packets the delay delivers, as the episode's observation does.
        e.predictors[link]->Reset();
        e.delivered[link] = -1;
      }
      if (seen > e.delivered[link]) {
        e.predictors[link]->Receive(Packet{seen, e.history[seen][j]});
        e.delivered[link] = seen;
      }
      e.estimate[link] = e.predictors[link]->Predict(t, e.history[t][j]).position;
    }
  }
}

void PredictorSlot::EstimateGroup(const std::vector<int>& ks) {
  GroupPredictor& model = *group_.model;
  const int h = spec_.num_hunters, n = model.config().state_dim;
  GroupStateScale scale;
  scale.volume = spec_.volume;
  const sim::DelayConfig& delay = spec_.episode.delay;
  std::vector<float> a(n), b(n);
  // Rows (env, step of the newest received state) to predict, grouped by
  // horizon (uniform after the warm-up).
  std::vector<std::vector<std::pair<int, int>>> by_horizon(delay.latency + delay.update_period + 1);
  for (int k : ks) {
    EnvState& e = *envs_[k];
    const int t = static_cast<int>(e.history.size()) - 1;
    if (group_.learn) {
      // Pairs (s − 1, s) whose newer state is at least L steps old.
      for (int s = e.fed + 1; s <= t - delay.latency; ++s) {
        EncodeGroupState(e.history[s - 1], scale, a.data());
        EncodeGroupState(e.history[s], scale, b.data());
        model.AddPair(a.data(), b.data());
        ++stats_.pairs_added;
        stats_.min_pair_age = std::min(stats_.min_pair_age, t - s);
        e.fed = s;
      }
    }
    // The channel is uniform (Create checks it): every link holds this step.
    const int sent = h > 1 ? e.Seen(0, 1, h) : t;
    const int horizon = t - sent;
    if (horizon == 0 || sent == 0) {
      // Warm-up (true states) or no pair yet: the received states as they are.
      for (int link = 0; link < h * h; ++link) {
        e.estimate[link] = e.history[sent][link % h].position;
      }
      continue;
    }
    by_horizon[std::min<size_t>(horizon, by_horizon.size() - 1)].push_back({k, sent});
  }
  for (size_t horizon = 1; horizon < by_horizon.size(); ++horizon) {
    const std::vector<std::pair<int, int>>& rows = by_horizon[horizon];  // (env, sent)
    if (rows.empty()) continue;
    const int m = static_cast<int>(rows.size());
    std::vector<float> first(static_cast<size_t>(m) * n), second(first.size()), out(first.size());
    std::vector<uint8_t> accepted(m);
    for (int r = 0; r < m; ++r) {
      const auto [k, sent] = rows[r];
      const EnvState& e = *envs_[k];
      EncodeGroupState(e.history[sent - 1], scale, first.data() + static_cast<size_t>(r) * n);
      EncodeGroupState(e.history[sent], scale, second.data() + static_cast<size_t>(r) * n);
    }
    model.Predict(first.data(), second.data(), m, static_cast<int>(horizon), out.data(),
                  accepted.data());
    for (int r = 0; r < m; ++r) {
      EnvState& e = *envs_[rows[r].first];
      for (int j = 0; j < h; ++j) {
        const sim::Vec3 p =
            DecodeHunter(out.data() + static_cast<size_t>(r) * n, j, scale).position;
        for (int i = 0; i < h; ++i) e.estimate[i * h + j] = p;
      }
      stats_.predictions += 1;
      stats_.accepted += accepted[r];
    }
  }
}

void PredictorSlot::Estimate(const std::vector<int>& ks) {
  if (group_.model != nullptr) {
    EstimateGroup(ks);
  } else {
    for (int k : ks) EstimatePerMate(k);
  }
  const int h = spec_.num_hunters;
  for (int k : ks) {
    const EnvState& e = *envs_[k];
    const int t = static_cast<int>(e.history.size()) - 1;
    for (int i = 0; i < h; ++i) {
      for (int j = 0; j < h; ++j) {
        if (j == i || e.Seen(i, j, h) == t) continue;  // age 0: nothing to predict
        stats_.position_error_sum += (e.estimate[i * h + j] - e.history[t][j].position).norm();
        ++stats_.position_error_count;
      }
    }
  }
}

void PredictorSlot::Rewrite(int k, float* obs) {
  EnvState& e = *envs_[k];
  const int h = spec_.num_hunters, d = spec_.observation_size();
  const int t = static_cast<int>(e.history.size()) - 1;
  mates_.resize(h - 1);
  for (int i = 0; i < h; ++i) {
    for (int slot = 1; slot < h; ++slot) mates_[slot - 1] = e.estimate[i * h + (i + slot) % h];
    codec_.WriteMates(e.history[t][i], mates_.data(), obs + static_cast<size_t>(i) * d);
  }
}

absl::Status PredictorSlot::Started(const std::vector<int>& envs, sim::BatchStep* out) {
  RETURN_IF_ERROR(CheckGlobal(*out));
  const int n = static_cast<int>(envs_.size());
  const int h = spec_.num_hunters, d = spec_.observation_size(), g = spec_.global_state_size();
  const int a = h * (h - 1);
  for (int k : envs) {
    StartEpisode(k, out->global_state.data() + static_cast<size_t>(k) * g,
                 out->information_age.data() + static_cast<size_t>(k) * a);
  }
  std::vector<int> all(n);
  for (int k = 0; k < n; ++k) all[k] = k;
  Estimate(all);
  for (int k : all) Rewrite(k, out->observation.data() + static_cast<size_t>(k) * h * d);
  return absl::OkStatus();
}

absl::Status PredictorSlot::Stepped(sim::BatchStep* out, bool auto_reset) {
  RETURN_IF_ERROR(CheckGlobal(*out));
  const int n = static_cast<int>(envs_.size());
  const int h = spec_.num_hunters, d = spec_.observation_size(), g = spec_.global_state_size();
  const int a = h * (h - 1);
  std::vector<int> ended, now;
  for (const auto& e : out->ended) ended.push_back(e.env);
  std::sort(ended.begin(), ended.end());
  // The ended episodes' last observations first, then every running env's
  // current one.
  for (int k : ended) {
    Record(k, out->final_global_state.data() + static_cast<size_t>(k) * g,
           out->final_information_age.data() + static_cast<size_t>(k) * a);
  }
  Estimate(ended);
  for (int k : ended) {
    Rewrite(k, out->final_observation.data() + static_cast<size_t>(k) * h * d);
    if (auto_reset) {
      StartEpisode(k, out->global_state.data() + static_cast<size_t>(k) * g,
                   out->information_age.data() + static_cast<size_t>(k) * a);
    } else {
      // An ended env stays ended: its observation is the final one.
      Rewrite(k, out->observation.data() + static_cast<size_t>(k) * h * d);
    }
  }
  for (int k = 0; k < n; ++k) {
    const bool has_ended = std::binary_search(ended.begin(), ended.end(), k);
    if (!has_ended) {
      Record(k, out->global_state.data() + static_cast<size_t>(k) * g,
             out->information_age.data() + static_cast<size_t>(k) * a);
    }
    if (!has_ended || auto_reset) now.push_back(k);
  }
  Estimate(now);
  for (int k : now) Rewrite(k, out->observation.data() + static_cast<size_t>(k) * h * d);
  if (group_.model != nullptr && group_.learn) {
    for (int i = 0; i < group_.train_steps_per_step; ++i) group_.model->TrainStep();
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
