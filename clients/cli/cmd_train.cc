// `auvhunt train`: the run flags (clients/cli/train_flags.h) or a run spec
// file, the run folder and the world servers, then clients/cli/train_run.h.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/server_flags.h"
#include "clients/cli/stop_signals.h"
#include "clients/cli/train_flags.h"
#include "clients/cli/train_ranks.h"
#include "clients/cli/train_run.h"
#include "common/status_macros.h"
#include "runs/run_spec.h"

namespace auvhunt::cli {
namespace {

// What `train` holds: the run's flags and the command's own.
struct TrainOptions {
  TrainFlags run;
  std::string out;
  bool resume = false;
  bool overwrite = false;  // move a run already in --out aside (never deleted)
  std::string server;
  wire::ClientSecurity security;
  bool quiet = false;
  bool check = false;           // set everything up, then exit without training
  std::string run_spec;         // a run spec file instead of the run's flags
  bool print_run_spec = false;  // print the resolved run spec and exit
  RankFlags ranks;              // data-parallel ranks (docs/distributed.md)
};

int Fail(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "auvhunt %s: %s\n", what.c_str(), std::string(status.message()).c_str());
  return 2;
}

// A --run-spec file, parsed and checked (errors name the spec's fields).
absl::StatusOr<runs::RunSpec> SpecFromFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("--run-spec: cannot read \"", path, "\""));
  std::ostringstream text;
  text << in.rdbuf();
  auto spec = runs::RunSpecFromJson(text.str());
  if (!spec.ok()) {
    return absl::Status(spec.status().code(),
                        absl::StrCat("--run-spec ", path, ": ", spec.status().message()));
  }
  if (auto s = spec->Validate(); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat("--run-spec ", path, ": ", s.message()));
  }
  return spec;
}

// With --run-spec: INVALID_ARGUMENT naming the first flag given that the
// spec holds (every flag but the command's own).
absl::Status OnlyCommandFlags(const CLI::App& train) {
  static const std::set<std::string> kCommandFlags = {
      "run-spec", "print-run-spec", "out",      "resume",  "overwrite",       "check", "quiet",
      "server",   "tls-ca",         "tls-cert", "tls-key", "auth-token-file", "help"};
  const std::vector<std::string>& rank_flags = RankFlags::Names();
  for (const CLI::Option* option : train.get_options()) {
    if (option->count() == 0 || option->get_lnames().empty()) continue;
    const std::string name = option->get_lnames().front();
    if (kCommandFlags.count(name) == 0 &&
        std::find(rank_flags.begin(), rank_flags.end(), name) == rank_flags.end()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--", name, ": not with --run-spec (the spec holds the run; edit it there)"));
    }
  }
  return absl::OkStatus();
}

int RunTrain(const TrainOptions& opt) {
  StopSignals stop;  // SIGTERM / Ctrl-C: checkpoint, then stop
  auto spec =
      opt.run_spec.empty() ? opt.run.Resolve(!opt.server.empty()) : SpecFromFile(opt.run_spec);
  if (!spec.ok()) return Fail("train", spec.status());
  if (opt.print_run_spec) {
    std::fputs(runs::RunSpecToJson(*spec).c_str(), stdout);
    return 0;
  }
  auto ranks = opt.ranks.Resolve();
  if (!ranks.ok()) return Fail("train", ranks.status());
  if ((opt.ranks.workers > 1 || ranks->world_size > 1) &&
      !learner::IsOnPolicy(spec->learner.algorithm)) {
    return Fail("train", absl::InvalidArgumentError(absl::StrCat(
                             opt.ranks.workers > 1 ? "--workers" : "--world-size",
                             ": data-parallel training is for --algo mappo (this run is ",
                             learner::AlgorithmName(spec->learner.algorithm), ")")));
  }
  const bool learned = spec->stack.predictor == "mlp" || spec->stack.predictor == "ssig";
  if ((opt.ranks.workers > 1 || ranks->world_size > 1) && learned) {
    return Fail("train", absl::InvalidArgumentError(absl::StrCat(
                             opt.ranks.workers > 1 ? "--workers" : "--world-size", ": the ",
                             spec->stack.predictor,
                             " predictor learns in each process apart; data-parallel runs take "
                             "hold, dead_reckoning, kalman or oracle")));
  }
  if (opt.ranks.workers > 1 && !opt.check) {
    return RunWorkers(opt.ranks, opt.out, opt.resume, opt.overwrite);
  }
  TrainDeployment d;
  d.ranks = *ranks;
  d.ranks.cancelled = [&stop] { return stop.requested(); };
  d.out = opt.out;
  d.resume = opt.resume;
  d.overwrite = opt.overwrite;
  d.check = opt.check;
  d.quiet = opt.quiet;
  d.server = opt.server;
  d.security = opt.security;
  d.stop_requested = [&stop] { return stop.requested(); };
  d.names_flags = opt.run_spec.empty();
  return TrainFromSpec(*spec, d);
}

// The command's own flags: the run folder, --run-spec and --print-run-spec.
void AddRunFolderFlags(CLI::App* train, TrainOptions* t) {
  train->add_option(
      "--out", t->out,
      "run folder (metrics.csv, eval.csv, checkpoints/, best/: the best milestone's actors); "
      "required but with --print-run-spec");
  train->add_option("--run-spec", t->run_spec,
                    "train the run a JSON run spec describes (what --print-run-spec prints; "
                    "docs/architecture.md#two-descriptions) instead of the run's flags: "
                    "only --out, --resume, --overwrite, --check, --quiet, --server and its "
                    "security flags go with it");
  train->add_flag("--print-run-spec", t->print_run_spec,
                  "print the run the flags (or --run-spec) describe, resolved, as a JSON run "
                  "spec, and exit");
  train->add_flag("--resume", t->resume,
                  "continue from the run folder's latest checkpoint (refused when it has none)");
  train->add_flag("--overwrite", t->overwrite,
                  "start afresh in a run folder that holds a run: the old one is moved to "
                  "OUT.replaced-N, never deleted (without --resume or --overwrite such a folder "
                  "is refused)");
}

}  // namespace

void AddTrainCommands(CLI::App* app, int* exit_code) {
  auto t = std::make_shared<TrainOptions>();
  auto* train = app->add_subcommand(
      "train", "Train hunters: SAC, S4AC, MADDPG or MAPPO (checkpoints are resumable)");
  t->run.Register(train);
  AddRunFolderFlags(train, t.get());
  train->add_option("--server", t->server, "train in worlds of auvhunt-world servers ADDR[,ADDR]");
  AddServerSecurityFlags(train, &t->security);
  train->add_flag("-q,--quiet", t->quiet, "no progress lines");
  t->ranks.Register(train);
  train->add_flag("--check", t->check,
                  "set the run up (flags, scenario, demos, servers) and exit without training: "
                  "exit status 0 when it would start");
  train->callback([=]() {
    if (!t->run_spec.empty()) {
      if (auto s = OnlyCommandFlags(*train); !s.ok()) {
        *exit_code = Fail("train", s);
        return;
      }
    }
    if (t->out.empty() && !t->print_run_spec) {
      *exit_code = Fail("train", absl::InvalidArgumentError("--out: a run folder is required"));
      return;
    }
    *exit_code = RunTrain(*t);
  });
}

}  // namespace auvhunt::cli
