#include "proto/wire.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "sim/env_spec_json.h"

namespace auvhunt::wire {

v1::Outcome ToProto(sim::Outcome outcome) { return static_cast<v1::Outcome>(outcome); }

sim::Outcome FromProto(v1::Outcome outcome) {
  const int v = static_cast<int>(outcome);
  return v >= 0 && v < sim::kNumOutcomes ? static_cast<sim::Outcome>(v) : sim::Outcome::kNone;
}

void ToProto(const sim::EpisodeSummary& in, v1::EpisodeSummary* out) {
  out->set_env(in.env);
  out->set_episode(in.episode);
  out->set_seed(in.seed);
  out->set_outcome(ToProto(in.outcome));
  out->set_steps(in.steps);
  out->set_first_detection_step(in.first_detection_step);
  out->set_mean_return(in.mean_return);
  out->set_mean_reward_per_step(in.mean_reward_per_step);
}

sim::EpisodeSummary FromProto(const v1::EpisodeSummary& in) {
  sim::EpisodeSummary s;
  s.env = in.env();
  s.episode = in.episode();
  s.seed = in.seed();
  s.outcome = FromProto(in.outcome());
  s.steps = in.steps();
  s.first_detection_step = in.first_detection_step();
  s.mean_return = in.mean_return();
  s.mean_reward_per_step = in.mean_reward_per_step();
  return s;
}

namespace {

void FieldsToProto(const std::vector<sim::FieldSpec>& in,
                   google::protobuf::RepeatedPtrField<v1::FieldSpec>* out) {
  for (const auto& f : in) {
    auto* p = out->Add();
    p->set_name(f.name);
    p->set_low(f.low);
    p->set_high(f.high);
  }
}

std::vector<sim::FieldSpec> FieldsFromProto(
    const google::protobuf::RepeatedPtrField<v1::FieldSpec>& in) {
  std::vector<sim::FieldSpec> out;
  for (const auto& f : in) out.push_back({f.name(), f.low(), f.high()});
  return out;
}

template <typename T>
void Assign(const google::protobuf::RepeatedField<T>& in, std::vector<T>* out) {
  out->assign(in.begin(), in.end());
}

absl::Status CheckSize(const char* field, size_t got, size_t expected) {
  if (got == expected) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": expected ", expected, " numbers, got ", got));
}

}  // namespace

void ToProto(const sim::EnvSpec& spec, int num_envs, const std::string& layout_json,
             v1::EnvSpec* out) {
  out->set_num_envs(num_envs);
  out->set_num_hunters(spec.num_hunters);
  FieldsToProto(spec.observation, out->mutable_observation());
  FieldsToProto(spec.action, out->mutable_action());
  FieldsToProto(spec.global_state, out->mutable_global_state());
  out->set_max_steps(spec.max_steps);
  out->set_spec_json(sim::SpecToJson(spec));
  for (int k = 0; k < sim::kNumRewardTerms; ++k) out->add_reward_terms(sim::RewardTermName(k));
  out->set_layout_json(layout_json);
}

sim::EnvSpec FromProto(const v1::EnvSpec& in) {
  if (!in.spec_json().empty()) {
    absl::StatusOr<sim::EnvSpec> full = sim::SpecFromJson(in.spec_json());
    if (full.ok()) return *std::move(full);
  }
  sim::EnvSpec spec;
  spec.num_hunters = in.num_hunters();
  spec.observation = FieldsFromProto(in.observation());
  spec.action = FieldsFromProto(in.action());
  spec.global_state = FieldsFromProto(in.global_state());
  spec.max_steps = in.max_steps();
  return spec;
}

void ToProto(const sim::BatchStep& step, const sim::EnvSpec& spec, bool global_state,
             v1::StepResponse* out) {
  const int n = static_cast<int>(step.episode.size());
  out->set_num_envs(n);
  out->set_num_hunters(spec.num_hunters);
  out->set_observation_dim(spec.observation_size());
  out->mutable_observation()->Add(step.observation.begin(), step.observation.end());
  out->mutable_reward()->Add(step.reward.begin(), step.reward.end());
  out->mutable_reward_terms()->Add(step.reward_terms.begin(), step.reward_terms.end());
  for (int k = 0; k < n; ++k) {
    out->add_terminated(step.terminated[k] != 0);
    out->add_truncated(step.truncated[k] != 0);
    out->add_outcome(ToProto(step.outcome[k]));
  }
  // Final observations travel only for the episodes that ended.
  const size_t row = static_cast<size_t>(spec.num_hunters) * spec.observation_size();
  const size_t g = spec.global_state_size();
  const size_t links = static_cast<size_t>(spec.num_hunters) * (spec.num_hunters - 1);
  const bool send_global = global_state && !step.global_state.empty();
  for (const auto& e : step.ended) {
    const auto first = step.final_observation.begin() + e.env * row;
    out->mutable_final_observation()->Add(first, first + row);
    const auto afirst = step.final_information_age.begin() + e.env * links;
    out->mutable_final_information_age()->Add(afirst, afirst + links);
    if (send_global) {
      const auto gfirst = step.final_global_state.begin() + e.env * g;
      out->mutable_final_global_state()->Add(gfirst, gfirst + g);
    }
  }
  if (send_global) {
    out->set_global_state_dim(spec.global_state_size());
    out->mutable_global_state()->Add(step.global_state.begin(), step.global_state.end());
  }
  out->mutable_information_age()->Add(step.information_age.begin(), step.information_age.end());
  out->mutable_episode()->Add(step.episode.begin(), step.episode.end());
  for (const auto& e : step.ended) ToProto(e, out->add_ended());
}

absl::Status FromProto(const v1::StepResponse& in, sim::BatchStep* out) {
  const size_t n = in.num_envs(), h = in.num_hunters(), d = in.observation_dim();
  const size_t g = in.global_state_dim();
  RETURN_IF_ERROR(CheckSize("observation", in.observation().size(), n * h * d));
  RETURN_IF_ERROR(CheckSize("reward", in.reward().size(), n * h));
  RETURN_IF_ERROR(
      CheckSize("reward_terms", in.reward_terms().size(), n * h * sim::kNumRewardTerms));
  RETURN_IF_ERROR(CheckSize("terminated", in.terminated().size(), n));
  RETURN_IF_ERROR(CheckSize("truncated", in.truncated().size(), n));
  RETURN_IF_ERROR(CheckSize("outcome", in.outcome().size(), n));
  const size_t ended = in.ended().size();
  RETURN_IF_ERROR(CheckSize("final_observation", in.final_observation().size(), ended * h * d));
  RETURN_IF_ERROR(CheckSize("global_state", in.global_state().size(), n * g));
  RETURN_IF_ERROR(CheckSize("final_global_state", in.final_global_state().size(), ended * g));
  for (const auto& e : in.ended()) {
    if (e.env() < 0 || static_cast<size_t>(e.env()) >= n) {
      return absl::InvalidArgumentError(absl::StrCat("ended.env: ", e.env(), " out of range"));
    }
  }
  const size_t links = h > 0 ? h * (h - 1) : 0;
  RETURN_IF_ERROR(CheckSize("information_age", in.information_age().size(), n * links));
  RETURN_IF_ERROR(
      CheckSize("final_information_age", in.final_information_age().size(), ended * links));
  RETURN_IF_ERROR(CheckSize("episode", in.episode().size(), n));
  Assign(in.observation(), &out->observation);
  Assign(in.reward(), &out->reward);
  Assign(in.reward_terms(), &out->reward_terms);
  out->terminated.assign(in.terminated().begin(), in.terminated().end());
  out->truncated.assign(in.truncated().begin(), in.truncated().end());
  out->outcome.clear();
  for (int o : in.outcome()) out->outcome.push_back(FromProto(static_cast<v1::Outcome>(o)));
  Assign(in.global_state(), &out->global_state);
  out->final_observation.assign(n * h * d, 0.0f);
  out->final_global_state.assign(n * g, 0.0f);
  out->final_information_age.assign(n * links, 0.0f);
  for (size_t i = 0; i < ended; ++i) {
    const size_t env = in.ended(i).env();
    std::copy_n(in.final_observation().begin() + i * h * d, h * d,
                out->final_observation.begin() + env * h * d);
    std::copy_n(in.final_global_state().begin() + i * g, g,
                out->final_global_state.begin() + env * g);
    std::copy_n(in.final_information_age().begin() + i * links, links,
                out->final_information_age.begin() + env * links);
  }
  Assign(in.information_age(), &out->information_age);
  out->episode.assign(in.episode().begin(), in.episode().end());
  out->ended.clear();
  for (const auto& e : in.ended()) out->ended.push_back(FromProto(e));
  return absl::OkStatus();
}

size_t StepReplyBytesBound(const sim::EnvSpec& spec, int num_envs, bool global_state) {
  const size_t n = static_cast<size_t>(num_envs);
  const size_t h = static_cast<size_t>(spec.num_hunters);
  const size_t links = h * (h > 0 ? h - 1 : 0);
  // float32 arrays; the final_* ones are as large as their live twins.
  size_t floats =
      2 * n * h * spec.observation_size() + n * h + n * h * sim::kNumRewardTerms + 2 * n * links;
  if (global_state) floats += 2 * n * spec.global_state_size();
  constexpr size_t kPerEnv = 3 + 10 + 80;  // flags and outcome, episode, EpisodeSummary
  constexpr size_t kFramingBytes = 256;    // shape fields, tags and lengths
  return 4 * floats + kPerEnv * n + kFramingBytes;
}

absl::StatusOr<sim::BatchConfig> ConfigFromProto(const v1::WorldConfig& c,
                                                 geometry::Layout* layout) {
  sim::BatchConfig config;
  config.num_envs = c.num_envs() == 0 ? 1 : c.num_envs();
  if (config.num_envs < 0) return absl::InvalidArgumentError("config.num_envs: must be >= 1");
  config.seed = c.seed();
  config.global_state = true;
  config.keep_trajectories = c.keep_trajectories();  // recording is off unless asked for
  if (c.keep_trajectories() < 0 || c.keep_trajectories() > 1000) {
    return absl::InvalidArgumentError("config.keep_trajectories: must be in [0, 1000]");
  }
  sim::EpisodeConfig& e = config.episode;
  if (c.has_latency()) e.delay.latency = c.latency();
  if (c.has_update_period()) e.delay.update_period = c.update_period();
  e.delay.loss_probability = c.loss_probability();
  e.delay.extra_latency_max = c.extra_latency_max();
  if (c.warmup() == "hold") {
    e.delay.warmup = sim::Warmup::kHold;
  } else if (!c.warmup().empty() && c.warmup() != "true") {
    return absl::InvalidArgumentError(
        absl::StrCat("config.warmup: unknown \"", c.warmup(), "\" (true, hold)"));
  }
  if (!c.reward().empty()) {
    absl::Status s = sim::ParseRewardPreset(c.reward(), &e.reward);
    if (!s.ok()) return absl::InvalidArgumentError(absl::StrCat("config.", s.message()));
  }
  e.jitter = c.jitter();
  e.relative_bearing = c.relative_bearing();
  e.team_potential = c.team_potential();
  e.evader_velocity = c.evader_velocity();
  e.ring_progress = c.ring_progress();
  e.ring_gaps = c.ring_gaps();
  e.max_steps = c.max_steps();
  config.layout_offset = c.layout_offset();
  if (c.seed_stride() != 0) config.seed_stride = c.seed_stride();
  if (!c.current_preset().empty() || c.has_current_speed()) {
    geometry::CurrentSpec current = layout->current.value_or(geometry::CurrentSpec{});
    if (!c.current_preset().empty()) {
      if (c.current_preset() != "paper_current" && c.current_preset() != "uniform_all" &&
          c.current_preset() != "shear") {
        return absl::InvalidArgumentError(absl::StrCat("config.current_preset: unknown \"",
                                                       c.current_preset(),
                                                       "\" (paper_current, uniform_all, shear)"));
      }
      current.preset = c.current_preset();
      if (!layout->current && !c.has_current_speed()) current.speed = 0.5;
    }
    if (c.has_current_speed()) {
      if (!(c.current_speed() >= 0.0 && c.current_speed() <= 10.0)) {
        return absl::InvalidArgumentError("config.current_speed: must be in [0, 10] m/s");
      }
      current.speed = c.current_speed();
    }
    layout->current = current;
  }
  absl::Status valid = config.Validate();
  if (!valid.ok()) return absl::InvalidArgumentError(absl::StrCat("config.", valid.message()));
  return config;
}

void ConfigToProto(const sim::BatchConfig& config, v1::WorldConfig* out) {
  out->set_num_envs(config.num_envs);
  out->set_latency(config.episode.delay.latency);
  out->set_update_period(config.episode.delay.update_period);
  out->set_loss_probability(config.episode.delay.loss_probability);
  out->set_extra_latency_max(config.episode.delay.extra_latency_max);
  out->set_warmup(config.episode.delay.warmup == sim::Warmup::kHold ? "hold" : "true");
  out->set_reward(sim::RewardPresetName(config.episode.reward));
  out->set_seed(config.seed);
  out->set_jitter(config.episode.jitter);
  out->set_relative_bearing(config.episode.relative_bearing);
  out->set_team_potential(config.episode.team_potential);
  out->set_evader_velocity(config.episode.evader_velocity);
  out->set_ring_progress(config.episode.ring_progress);
  out->set_ring_gaps(config.episode.ring_gaps);
  out->set_layout_offset(config.layout_offset);
  if (config.seed_stride != 1) out->set_seed_stride(config.seed_stride);
  out->set_max_steps(config.episode.max_steps);
  out->set_keep_trajectories(config.keep_trajectories);
}

}  // namespace auvhunt::wire
