// Demonstrations recorded from the scripted or OMPL hunters, from the
// world's view: what `auvhunt demos` writes and what `train --preset
// teacher` records into its run folder.
#ifndef AUVHUNT_CLIENTS_CLI_DEMO_RECORDING_H_
#define AUVHUNT_CLIENTS_CLI_DEMO_RECORDING_H_

#include <string>

#include "absl/status/statusor.h"
#include "clients/cli/env_stack.h"
#include "learner/demo_file.h"

namespace auvhunt::cli {

// What to record.
struct DemoRecording {
  std::string policy = "scripted-v2";  // a scripted variant, or ompl-v2 / ompl-v1
  int episodes = 200;                  // in [1, 100000]
  int envs = 16;                       // episodes stepped together (at most `episodes`)
  std::string predictor_from;          // recorded in the header (see learner/demo_file.h)
  std::string command;                 // recorded in the header
  bool quiet = false;                  // no "recording ..." line on stderr
};

// Records `r.episodes` episodes of `r.policy` in the episodes of `stack`
// (its scenario, back-end and episode configuration; its batch's size and
// seeds are set here: demo episode e has seed learner::kDemoSeed + e, start
// jitter on, global state on). INVALID_ARGUMENT naming --policy or
// --episodes for a bad value.
absl::StatusOr<learner::DemoSet> RecordDemoSet(StackConfig stack, const DemoRecording& r);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_DEMO_RECORDING_H_
