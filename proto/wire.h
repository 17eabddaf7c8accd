// Conversions between the auvhunt.v1 messages and the core structs, shared by
// the world service and the remote environment. Core modules never see
// protobuf; this is the only place the two meet.
#ifndef AUVHUNT_PROTO_WIRE_H_
#define AUVHUNT_PROTO_WIRE_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "auvhunt/v1/world.pb.h"
#include "geometry/layout.h"
#include "sim/batched_env.h"

namespace auvhunt::wire {

v1::Outcome ToProto(sim::Outcome outcome);
sim::Outcome FromProto(v1::Outcome outcome);

void ToProto(const sim::EpisodeSummary& in, v1::EpisodeSummary* out);
sim::EpisodeSummary FromProto(const v1::EpisodeSummary& in);

void ToProto(const sim::EnvSpec& spec, int num_envs, const std::string& layout_json,
             v1::EnvSpec* out);
sim::EnvSpec FromProto(const v1::EnvSpec& in);

// Fills a response from a batch step; global state only when `global_state`.
void ToProto(const sim::BatchStep& step, const sim::EnvSpec& spec, bool global_state,
             v1::StepResponse* out);
// An upper bound on the serialized size of a Reset or Step reply of a world
// of `num_envs` envs with this spec, every env ending in the step (its final
// arrays filled), with global state when `global_state`.
size_t StepReplyBytesBound(const sim::EnvSpec& spec, int num_envs, bool global_state);
// Reads a response back, checking every array's size against the shape it
// declares (INVALID_ARGUMENT naming the field otherwise).
absl::Status FromProto(const v1::StepResponse& in, sim::BatchStep* out);

// The batch configuration of a WorldConfig, applying its current overrides
// to `layout`. INVALID_ARGUMENT names the config field.
absl::StatusOr<sim::BatchConfig> ConfigFromProto(const v1::WorldConfig& config,
                                                 geometry::Layout* layout);
// The WorldConfig of a batch configuration (for clients).
void ConfigToProto(const sim::BatchConfig& config, v1::WorldConfig* out);

}  // namespace auvhunt::wire

#endif  // AUVHUNT_PROTO_WIRE_H_
