#include "clients/cli/trajectory_saver.h"

#include <algorithm>
#include <utility>

#include "common/atomic_file.h"
#include "remote/remote_batched_env.h"
#include "sim/local_batched_env.h"
#include "sim/trajectory.h"

namespace auvhunt::cli {

int LocalTrajectoriesToKeep(int num_envs) { return num_envs; }
int RemoteTrajectoriesToKeep(int num_envs) { return std::max(8, num_envs); }

TrajectorySaver::TrajectorySaver(const EnvStack& stack, int episode, std::string path)
    : stack_(stack), episode_(episode), path_(std::move(path)) {}

void TrajectorySaver::operator()(const sim::BatchStep& step) {
  if (saved_ || !status_.ok()) return;
  if (stack_.local != nullptr) {
    for (const auto& rec : stack_.local->recorded()) {
      if (rec.summary.episode != episode_) continue;
      status_ =
          sim::WriteTrajectoryFile(path_, rec.world->layout(), rec, stack_.batch->spec().episode);
      saved_ = status_.ok();
      return;
    }
    return;
  }
  for (const auto& e : step.ended) {
    if (e.episode != episode_) continue;
    auto json = stack_.remote->FetchTrajectory(e.episode);
    if (!json.ok()) {
      status_ = json.status();
      return;
    }
    status_ = WriteFileAtomically(path_, *json);
    saved_ = status_.ok();
    return;
  }
}

}  // namespace auvhunt::cli
