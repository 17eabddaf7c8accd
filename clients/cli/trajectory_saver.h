// Saves one episode's trajectory (sim/trajectory.h's JSON) while a batch of
// episodes runs, in-process or on world servers: `auvhunt run
// --trajectory-out` and the trajectory figures of `auvhunt compare`.
#ifndef AUVHUNT_CLIENTS_CLI_TRAJECTORY_SAVER_H_
#define AUVHUNT_CLIENTS_CLI_TRAJECTORY_SAVER_H_

#include <string>

#include "absl/status/status.h"
#include "clients/cli/env_stack.h"
#include "sim/batched_env.h"

namespace auvhunt::cli {

// How many finished episodes the stack must keep for a saver to find its
// episode: set StackConfig's batch.keep_trajectories and
// remote_keep_trajectories to these before building the stack.
int LocalTrajectoriesToKeep(int num_envs);
int RemoteTrajectoriesToKeep(int num_envs);

// Called with every step of the run; writes episode `episode` to `path` when
// it ends. The stack must outlive the saver.
class TrajectorySaver {
 public:
  TrajectorySaver(const EnvStack& stack, int episode, std::string path);
  void operator()(const sim::BatchStep& step);
  // Whether the file was written.
  bool saved() const { return saved_; }
  // The first error met writing or fetching it (OK while none).
  const absl::Status& status() const { return status_; }

 private:
  const EnvStack& stack_;
  int episode_;
  std::string path_;
  bool saved_ = false;
  absl::Status status_;
};

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_TRAJECTORY_SAVER_H_
