// `auvhunt train` from a run spec: the run folder, the layouts, the training
// and evaluation stacks and the learner, built from one runs::RunSpec (the
// flags' resolved one, or `--run-spec FILE`'s), then trained. The command's
// own parts (where the run's files go, which world servers step it) come
// beside it, never in it.
#ifndef AUVHUNT_CLIENTS_CLI_TRAIN_RUN_H_
#define AUVHUNT_CLIENTS_CLI_TRAIN_RUN_H_

#include <functional>
#include <string>

#include "absl/status/status.h"
#include "learner/collective.h"
#include "proto/security.h"
#include "runs/run_spec.h"

namespace auvhunt::cli {

// What `train` adds to a run spec: the command's, not the run's.
struct TrainDeployment {
  std::string out;         // the run folder (required)
  bool resume = false;     // continue from its latest checkpoint
  bool overwrite = false;  // move a run already there aside (never deleted)
  bool check = false;      // set everything up, print "ok: ...", and exit
  bool quiet = false;      // no progress lines
  std::string server;      // world servers ADDR[,ADDR]; empty = in-process
  wire::ClientSecurity security;
  // Polled after every batch step: true = checkpoint and stop (SIGTERM).
  std::function<bool()> stop_requested;
  // Errors name `train`'s flags (the spec was resolved from them) rather
  // than the spec's fields (a --run-spec file).
  bool names_flags = false;
  // This process's rank of a data-parallel run (world_size 1: alone).
  learner::CollectiveConfig ranks;
};

// Trains the run `spec` describes; the exit status of `auvhunt train` (0, or
// 2 after printing "auvhunt train: " and the error).
int TrainFromSpec(const runs::RunSpec& spec, const TrainDeployment& deployment);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_TRAIN_RUN_H_
