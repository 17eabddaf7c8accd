#include "sim/env_config.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace auvhunt::sim {

const char* RewardTermName(int term) {
  static const char* const kNames[kNumRewardTerms] = {"safe",    "encircle", "holding",
                                                      "hunting", "finish",   "shaping"};
  return term >= 0 && term < kNumRewardTerms ? kNames[term] : "unknown";
}

absl::Status EpisodeConfig::Validate() const {
  if (delay.latency < 0 || delay.latency > 100) {
    return absl::InvalidArgumentError("delay.latency: must be in [0, 100] steps");
  }
  if (delay.update_period < 1 || delay.update_period > 100) {
    return absl::InvalidArgumentError("delay.update_period: must be in [1, 100] steps");
  }
  if (!(delay.loss_probability >= 0.0 && delay.loss_probability < 1.0)) {
    return absl::InvalidArgumentError("delay.loss_probability: must be in [0, 1)");
  }
  if (delay.extra_latency_max < 0 || delay.extra_latency_max > 100) {
    return absl::InvalidArgumentError("delay.extra_latency_max: must be in [0, 100] steps");
  }
  if (!(gamma > 0.0 && gamma <= 1.0)) return absl::InvalidArgumentError("gamma: must be in (0, 1]");
  if (max_steps < 0 || max_steps > 100000) {
    return absl::InvalidArgumentError("max_steps: must be in [0, 100000] (0 = layout's)");
  }
  if (team_potential && reward != RewardPreset::kTeam) {
    return absl::InvalidArgumentError("team_potential: needs reward team");
  }
  if (!(dt > 0.0 && dt <= 10.0)) return absl::InvalidArgumentError("dt: must be in (0, 10] s");
  if (!(vehicle.substep_s > 0.0 && vehicle.substep_s <= 0.1)) {
    return absl::InvalidArgumentError("vehicle.substep_s: must be in (0, 0.1] s");
  }
  return absl::OkStatus();
}

absl::Status ParseRewardPreset(const std::string& name, RewardPreset* preset) {
  if (name == "paper") {
    *preset = RewardPreset::kPaper;
  } else if (name == "shaped") {
    *preset = RewardPreset::kShaped;
  } else if (name == "progress") {
    *preset = RewardPreset::kProgress;
  } else if (name == "team") {
    *preset = RewardPreset::kTeam;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("reward: unknown preset \"", name, "\" (paper, shaped, progress, team)"));
  }
  return absl::OkStatus();
}

const char* RewardPresetName(RewardPreset preset) {
  switch (preset) {
    case RewardPreset::kShaped:
      return "shaped";
    case RewardPreset::kProgress:
      return "progress";
    case RewardPreset::kTeam:
      return "team";
    default:
      return "paper";
  }
}

EnvSpec MakeEnvSpec(int num_hunters, const EpisodeConfig& episode, const geometry::Box& volume,
                    const geometry::SonarConfig& sonar) {
  EnvSpec spec;
  spec.num_hunters = num_hunters;
  spec.max_steps = episode.max_steps;
  spec.episode = episode;
  spec.volume = volume;
  spec.sonar = sonar;
  const bool relative_bearing = episode.relative_bearing;
  auto& o = spec.observation;
  o.push_back({"x", -1, 1});
  o.push_back({"y", -1, 1});
  o.push_back({"z", -1, 1});
  o.push_back({"psi", -1, 1});
  o.push_back({"u", -1, 1});
  o.push_back({"w", -1, 1});
  o.push_back({"r", -10, 10});
  const char* phi = relative_bearing ? "rel_phi" : "phi";
  auto add_target = [&](const std::string& prefix) {
    o.push_back({absl::StrCat(prefix, ".", phi), -1, 1});
    o.push_back({absl::StrCat(prefix, ".dp"), 0, 2});
    o.push_back({absl::StrCat(prefix, ".dz"), -1, 1});
  };
  for (int k = 1; k < num_hunters; ++k) add_target(absl::StrCat("mate", k));
  add_target("evader");
  add_target("centroid");
  for (int z = 1; z <= 6; ++z) {
    o.push_back({absl::StrCat("sonar", z, ".delta"), -1, 1});
    o.push_back({absl::StrCat("sonar", z, ".d"), 0, 1});
  }
  if (episode.evader_velocity) {
    o.push_back({"evader.v_forward", -2, 2});
    o.push_back({"evader.v_left", -2, 2});
  }
  if (episode.ring_progress) o.push_back({"ring.progress", 0, 1});
  if (episode.ring_gaps) {
    for (const char* f : {"ring.gap_ahead", "ring.gap_behind", "ring.largest_gap"}) {
      o.push_back({f, -1, 1});
    }
  }
  spec.action = {{"du", -1, 1}, {"dw", -1, 1}, {"dpsi", -1, 1}};
  auto& g = spec.global_state;
  for (int i = 0; i < num_hunters; ++i) {
    for (const char* f : {"x", "y", "z", "psi", "u", "w", "r"}) {
      g.push_back({absl::StrCat("hunter", i, ".", f), -1e4f, 1e4f});
    }
  }
  for (const char* f : {"x", "y", "z", "vx", "vy", "vz"}) {
    g.push_back({absl::StrCat("evader.", f), -1e4f, 1e4f});
  }
  g.push_back({"t_frac", 0, 1});
  return spec;
}

}  // namespace auvhunt::sim
