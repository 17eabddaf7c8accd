// The one JSON mapping of an environment spec (format "auvhunt.env_spec.v1"):
// its fields, names and bounds with the resolved episode configuration,
// volume and sonar. Checkpoints, exported actors, demonstration files,
// GetSpec over gRPC and the Python client all carry this value.
#ifndef AUVHUNT_SIM_ENV_SPEC_JSON_H_
#define AUVHUNT_SIM_ENV_SPEC_JSON_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/env_config.h"

namespace auvhunt::sim {

inline constexpr char kEnvSpecFormat[] = "auvhunt.env_spec.v1";

// The spec as one JSON object (compact); doubles round-trip exactly.
std::string SpecToJson(const EnvSpec& spec);

// Parses SpecToJson's output. INVALID_ARGUMENT naming the missing or bad
// field ("env_spec.episode.delay.latency: ...").
absl::StatusOr<EnvSpec> SpecFromJson(const std::string& json);

// An episode configuration alone, as SpecToJson writes it under "episode",
// and back (INVALID_ARGUMENT naming what is missing or bad).
std::string EpisodeConfigToJson(const EpisodeConfig& episode);
absl::StatusOr<EpisodeConfig> EpisodeConfigFromJson(const std::string& json);

// The first field, as a dotted path in SpecToJson's order, where `there`
// and `here` differ, with both values: e.g. "episode.delay.latency is 2
// there but 0 here". Empty when they agree on every field not under one of
// the `ignored` prefixes (e.g. {"volume", "max_steps"}). When the first is a
// list of fields of another length, an episode setting that differs (the
// cause, e.g. episode.evader_velocity) is named instead.
std::string SpecDifference(const EnvSpec& there, const EnvSpec& here,
                           const std::vector<std::string>& ignored = {});

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_ENV_SPEC_JSON_H_
