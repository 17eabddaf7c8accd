// `train`'s data-parallel flags (docs/distributed.md): `--workers N` starts N
// ranks of the run on this machine; `--rank R --world-size N --rendezvous
// ADDR` makes this process one rank of a run across machines.
#ifndef AUVHUNT_CLIENTS_CLI_TRAIN_RANKS_H_
#define AUVHUNT_CLIENTS_CLI_TRAIN_RANKS_H_

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "learner/collective.h"

namespace auvhunt::cli {

// What the flags hold.
struct RankFlags {
  int workers = 1;  // ranks to start on this machine (1: this process trains alone)
  learner::CollectiveConfig ranks;
  std::string token_file;  // the run's bearer token (first line), sent and checked
  // The --rendezvous store's TLS: rank 0 serves with cert + key, every rank
  // checks it against ca.
  std::string tls_cert, tls_key, tls_ca;
  double rank_exit_grace_s = 60.0;  // --workers: how long the others get after one rank fails

  // Adds the flags to `train`.
  void Register(CLI::App* train);
  // The names of the flags (without dashes) that the learner service keeps
  // out of a request's free-form options.
  static const std::vector<std::string>& Names();
  // ranks with the security fields filled; INVALID_ARGUMENT naming the flag
  // for flags that do not go together (--workers with --rank, …).
  absl::StatusOr<learner::CollectiveConfig> Resolve() const;
};

// `--workers N`: prepares the run folder (`resume`, `overwrite` as
// PrepareRunFolder), then runs this command N times (this process's
// arguments without --workers and --overwrite, with --rank R --world-size N
// --rendezvous file:…), rank 0 on this terminal, rank R's output in
// OUT/ranks/R.log. A stop signal is passed on to every rank; when one rank
// fails (or is killed) the others get `rank_exit_grace_s` to stop on their
// own before they are killed. The command's exit status (0: every rank 0).
int RunWorkers(const RankFlags& flags, const std::string& out, bool resume, bool overwrite);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_TRAIN_RANKS_H_
