#include "server/learner_service.h"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/atomic_file.h"
#include "common/short_text.h"
#include "common/status_macros.h"
#include "geometry/layout.h"
#include "geometry/scenarios.h"
#include "learner/algorithm.h"
#include "nlohmann/json.hpp"
#include "proto/credentials.h"
#include "server/guarded_call.h"
#include "server/job_requests.h"

namespace auvhunt::server {
namespace fs = std::filesystem;
namespace {

v1::RunState ToProto(RunState state) {
  switch (state) {
    case RunState::kRunning:
      return v1::RUN_STATE_RUNNING;
    case RunState::kFinished:
      return v1::RUN_STATE_FINISHED;
    case RunState::kStopped:
      return v1::RUN_STATE_STOPPED;
    case RunState::kFailed:
      return v1::RUN_STATE_FAILED;
    case RunState::kInterrupted:
      return v1::RUN_STATE_INTERRUPTED;
  }
  return v1::RUN_STATE_UNSPECIFIED;
}

// How long StartRun waits for each of the service's world servers to answer.
constexpr double kWorldProbeSeconds = 10.0;

double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

LearnerServiceImpl::LearnerServiceImpl(RunStore* store, ChildProcesses* children,
                                       LearnerServiceOptions options)
    : store_(store), children_(children), options_(std::move(options)) {}

std::vector<std::string> LearnerServiceImpl::WorldFlags() const {
  std::vector<std::string> flags;
  if (options_.worlds.empty()) return flags;
  flags = {"--server", options_.worlds};
  const wire::ClientSecurity& s = options_.world_security;
  if (!s.tls_ca_file.empty()) flags.insert(flags.end(), {"--tls-ca", s.tls_ca_file});
  if (!s.tls_cert_file.empty()) flags.insert(flags.end(), {"--tls-cert", s.tls_cert_file});
  if (!s.tls_key_file.empty()) flags.insert(flags.end(), {"--tls-key", s.tls_key_file});
  if (!s.auth_token_file.empty()) {
    flags.insert(flags.end(), {"--auth-token-file", s.auth_token_file});
  }
  return flags;
}

absl::StatusOr<RunRecord> LearnerServiceImpl::OwnedRun(const std::string& run_id,
                                                       const std::string& owner) const {
  auto record = store_->Get(run_id);
  if (record.ok() && record->owner != owner) {
    return absl::NotFoundError(absl::StrCat("run_id: no run \"", ShortText(run_id), "\""));
  }
  return record;
}

absl::Status LearnerServiceImpl::TakeRunSlot(const std::string& owner, int slots) {
  absl::MutexLock lock(&mu_);
  if (service_stopping_) return absl::UnavailableError("the learner service is stopping");
  if (slots > options_.max_runs) {
    return absl::ResourceExhaustedError(
        absl::StrCat("workers: ", slots, " ranks need as many cores, the server's --max-runs is ",
                     options_.max_runs));
  }
  if (run_slots_ + slots > options_.max_runs) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "runs: ", run_slots_, " runs are running", slots > 1 ? " (a rank counts as a run)" : "",
        ", the server's --max-runs is ", options_.max_runs));
  }
  int& mine = owner_slots_[owner];
  if (options_.max_runs_per_token > 0 && mine + slots > options_.max_runs_per_token) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "runs: ", mine, " of ", options_.tokens.enabled() ? "this token's" : "the callers'",
        " runs are running, the server's --max-runs-per-token is ", options_.max_runs_per_token,
        options_.tokens.enabled() ? "" : " (without tokens every caller shares it)"));
  }
  mine += slots;
  run_slots_ += slots;
  return absl::OkStatus();
}

void LearnerServiceImpl::ReleaseRunSlotLocked(const std::string& owner, int slots) {
  run_slots_ -= slots;
  if ((owner_slots_[owner] -= slots) <= 0) owner_slots_.erase(owner);
}

void LearnerServiceImpl::ReleaseRunSlot(const std::string& owner, int slots) {
  absl::MutexLock lock(&mu_);
  ReleaseRunSlotLocked(owner, slots);
}

absl::Status LearnerServiceImpl::Fill(const RunRecord& record, v1::Run* run) const {
  const RunTally tally = ReadRunTally(store_->RunDir(record.run_id));
  run->set_run_id(record.run_id);
  run->set_state(ToProto(record.state));
  run->set_message(record.message);
  for (const auto& a : record.args) run->add_args(a);
  run->set_algorithm(record.algorithm);
  run->set_scenario(record.scenario);
  run->set_episodes(tally.episodes);
  run->set_episodes_target(record.episodes_target);
  run->set_env_steps_target(record.env_steps_target);
  run->set_created_unix_s(record.created_unix_s);
  run->set_newest_checkpoint(tally.newest_checkpoint);
  return absl::OkStatus();
}

absl::Status LearnerServiceImpl::Launch(RunRecord record, bool resume) {
  const std::string dir = store_->RunDir(record.run_id);
  ChildSpec spec;
  spec.argv = {options_.auvhunt_binary};
  spec.argv.insert(spec.argv.end(), record.args.begin(), record.args.end());
  spec.argv.insert(spec.argv.end(), {"--out", dir});
  if (resume) spec.argv.push_back("--resume");
  spec.log_file = dir + "/train.log";
  record.state = RunState::kRunning;
  record.message = resume ? "resumed" : "";
  RETURN_IF_ERROR(store_->Put(record));
  const std::string id = record.run_id;
  {
    // A placeholder until the pid is known: the child may end before Start
    // returns, and RunEnded (on the reaping thread) then erases it.
    absl::MutexLock lock(&mu_);
    running_[id] = 0;
  }
  auto pid = children_->Start(spec, [this, id](ChildExit e) { RunEnded(id, e); });
  absl::MutexLock lock(&mu_);
  if (!pid.ok()) {
    running_.erase(id);
    record.state = RunState::kFailed;
    record.message = std::string(pid.status().message());
    (void)store_->Put(record);
    ReleaseRunSlotLocked(record.owner, record.workers);
    return pid.status();
  }
  auto it = running_.find(id);
  if (it != running_.end()) it->second = *pid;
  launched_[id] = absl::Now();
  return absl::OkStatus();
}

double LearnerServiceImpl::SessionSeconds(const std::string& run_id) {
  absl::MutexLock lock(&mu_);
  auto it = launched_.find(run_id);
  return it == launched_.end() ? 0.0 : absl::ToDoubleSeconds(absl::Now() - it->second);
}

void LearnerServiceImpl::RunEnded(const std::string& run_id, ChildExit exit) {
  auto record = store_->Get(run_id);
  absl::MutexLock lock(&mu_);
  running_.erase(run_id);
  launched_.erase(run_id);
  ReleaseRunSlotLocked(record.ok() ? record->owner : "", record.ok() ? record->workers : 1);
  const bool asked = stopping_.erase(run_id) > 0;
  if (record.ok()) {
    const RunTally tally = ReadRunTally(store_->RunDir(run_id));
    const bool done =
        record->env_steps_target > 0
            ? std::max(tally.transitions, tally.checkpoint_env_steps) >= record->env_steps_target
            : tally.episodes >= record->episodes_target;
    if (exit.ok() && done) {
      record->state = RunState::kFinished;
      record->message = "";
    } else if (exit.ok() || ((asked || service_stopping_) && exit.signal == SIGTERM)) {
      // (A SIGTERM before train set its handler up ends it at once; its
      // newest checkpoint is where it resumes, as after a checkpoint.)
      record->state = service_stopping_ && !asked ? RunState::kInterrupted : RunState::kStopped;
      record->message = asked ? "stopped by StopRun (ResumeRun continues it)"
                        : service_stopping_
                            ? "the learner service stopped (ResumeRun continues it)"
                            : "stopped by its --max-minutes (ResumeRun continues it)";
    } else {
      record->state = RunState::kFailed;
      const std::string why = ErrorLine(store_->RunDir(run_id) + "/train.log");
      record->message = exit.signal != 0 ? absl::StrCat("ended by signal ", exit.signal)
                                         : absl::StrCat("exit status ", exit.exit_code,
                                                        why.empty() ? "" : ": ", why);
    }
    (void)store_->Put(*record);
  }
  ended_.SignalAll();
}

absl::Status LearnerServiceImpl::ProbeWorlds() const {
  if (options_.worlds.empty()) return absl::OkStatus();
  for (const std::string& address :
       std::vector<std::string>(absl::StrSplit(options_.worlds, ','))) {
    auto channel = wire::OpenChannel(address, options_.world_security);
    if (!channel.ok()) {
      return absl::UnavailableError(
          absl::StrCat("the service's --world: ", channel.status().message()));
    }
    const auto deadline = std::chrono::system_clock::now() +
                          std::chrono::milliseconds(static_cast<int>(kWorldProbeSeconds * 1000));
    if (!(*channel)->WaitForConnected(deadline)) {
      return absl::UnavailableError(absl::StrCat("the service's --world: no world server at ",
                                                 address, " (not reachable within ",
                                                 kWorldProbeSeconds, " s)"));
    }
  }
  return absl::OkStatus();
}

absl::Status LearnerServiceImpl::LaunchRunSpec(runs::RunSpec spec, const NewRun& run,
                                               v1::Run* reply) {
  const int workers = std::max(1, run.workers);
  if (run.workers < 0 || run.workers > 64) {
    return absl::InvalidArgumentError("workers: must be in [0, 64]");
  }
  if (workers > 1 && !learner::IsOnPolicy(spec.learner.algorithm)) {
    return absl::InvalidArgumentError(
        absl::StrCat("workers: data-parallel training is for algorithm mappo (this run is ",
                     learner::AlgorithmName(spec.learner.algorithm), ")"));
  }
  RETURN_IF_ERROR(ProbeWorlds());
  RETURN_IF_ERROR(TakeRunSlot(run.owner, workers));
  bool launched = false;
  auto release = absl::MakeCleanup([&] {
    if (!launched) ReleaseRunSlot(run.owner, workers);
  });
  ASSIGN_OR_RETURN(const std::string id, store_->NewRunId());
  const std::string dir = store_->RunDir(id);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!run.layout_json.empty()) {
    spec.scenario = dir + "/layout.json";
    RETURN_IF_ERROR(WriteFileAtomically(spec.scenario, run.layout_json));
  }
  const std::string spec_file = dir + "/run_spec.json";
  RETURN_IF_ERROR(WriteFileAtomically(spec_file, runs::RunSpecToJson(spec)));
  RunRecord record;
  record.run_id = id;
  record.args = {"train", "--run-spec", spec_file};
  if (workers > 1) record.args.insert(record.args.end(), {"--workers", std::to_string(workers)});
  record.workers = workers;
  const std::vector<std::string> worlds = WorldFlags();
  record.args.insert(record.args.end(), worlds.begin(), worlds.end());
  record.algorithm = learner::AlgorithmName(spec.learner.algorithm);
  record.scenario = run.scenario_label;
  record.created_unix_s = NowUnix();
  record.owner = run.owner;
  if (learner::IsOnPolicy(spec.learner.algorithm)) {
    record.env_steps_target = spec.learner.mappo.env_steps;
  } else {
    record.episodes_target = spec.learner.episodes;
  }
  record.wall_cap_s = spec.learner.max_wall_s;
  launched = true;  // Launch releases the slot when it fails
  RETURN_IF_ERROR(Launch(record, /*resume=*/false));
  ASSIGN_OR_RETURN(const RunRecord stored, store_->Get(id));
  return Fill(stored, reply);
}

absl::Status LearnerServiceImpl::StartRunFromFields(const v1::StartRunRequest& request,
                                                    const std::string& owner, v1::Run* reply) {
  const bool by_name = !request.scenario().empty(), by_json = !request.layout_json().empty();
  if (by_name == by_json) {
    return absl::InvalidArgumentError("scenario or layout_json: give exactly one");
  }
  geometry::Layout layout;
  if (by_name) {
    RETURN_IF_ERROR(CheckScenarioName("scenario", request.scenario()));
  } else {
    auto parsed = geometry::ParseLayout(request.layout_json());
    if (!parsed.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("layout_json: ", parsed.status().message()));
    }
    if (parsed->octomap) {
      return absl::InvalidArgumentError(
          "layout_json.octomap: server-side map files cannot be named by a remote client");
    }
    layout = *std::move(parsed);
  }
  ASSIGN_OR_RETURN(runs::RunSpec spec,
                   RequestFlagsRunSpec(request, store_->DemosDir(), store_->CurriculaDir(),
                                       !options_.worlds.empty()));
  if (!spec.stack.demos.empty()) {
    if (by_name) {
      ASSIGN_OR_RETURN(auto set, geometry::LoadLayoutSet(request.scenario()));
      layout = set.front();
    }
    RETURN_IF_ERROR(CheckDemosFitRun(spec, layout, "demos"));
  }
  NewRun run;
  run.owner = owner;
  run.workers = request.workers();
  run.scenario_label = by_name ? request.scenario() : "layout_json";
  run.layout_json = request.layout_json();
  return LaunchRunSpec(std::move(spec), run, reply);
}

absl::Status LearnerServiceImpl::StartRunFromSpec(const v1::StartRunRequest& request,
                                                  const std::string& owner, v1::Run* reply) {
  ASSIGN_OR_RETURN(runs::RunSpec spec, RequestRunSpec(request, store_->DemosDir()));
  if (!spec.stack.demos.empty()) {
    ASSIGN_OR_RETURN(auto set, geometry::LoadLayoutSet(spec.scenario));
    RETURN_IF_ERROR(CheckDemosFitRun(spec, set.front(), "run_spec_json.stack.demos"));
  }
  NewRun run;
  run.owner = owner;
  run.workers = request.workers();
  run.scenario_label = spec.scenario;
  return LaunchRunSpec(std::move(spec), run, reply);
}

grpc::Status LearnerServiceImpl::StartRun(grpc::ServerContext* context,
                                          const v1::StartRunRequest* request, v1::Run* reply) {
  return GuardedCall("StartRun", options_.tokens, *context,
                     [&](const std::string& token) -> absl::Status {
                       const std::string owner = OwnerOf(token);
                       if (!request->run_spec_json().empty()) {
                         return StartRunFromSpec(*request, owner, reply);
                       }
                       return StartRunFromFields(*request, owner, reply);
                     });
}

grpc::Status LearnerServiceImpl::WatchRun(grpc::ServerContext* context,
                                          const v1::WatchRunRequest* request,
                                          grpc::ServerWriter<v1::RunProgress>* writer) {
  return GuardedCall(
      "WatchRun", options_.tokens, *context, [&](const std::string& token) -> absl::Status {
        double interval = request->interval_s() == 0 ? 1.0 : request->interval_s();
        if (!(interval >= 0.05 && interval <= 60)) {
          return absl::InvalidArgumentError("interval_s: must be in [0.05, 60] (0 = 1 s)");
        }
        RETURN_IF_ERROR(OwnedRun(request->run_id(), OwnerOf(token)).status());
        for (;;) {
          ASSIGN_OR_RETURN(RunRecord record, store_->Get(request->run_id()));
          const RunTally t = ReadRunTally(store_->RunDir(record.run_id));
          v1::RunProgress p;
          p.set_state(ToProto(record.state));
          p.set_episode(t.episodes);
          p.set_episodes_target(record.episodes_target);
          p.set_env_steps_target(record.env_steps_target);
          p.set_transitions(t.transitions);
          p.set_updates(t.updates);
          p.set_recent_episodes(t.recent_episodes);
          p.set_recent_success(t.recent_success);
          p.set_level(t.level);
          p.set_recent_level_success(t.recent_level_success);
          p.set_recent_reward_per_step(t.recent_reward_per_step);
          p.set_updates_per_s(t.updates_per_s);
          const double work_s =
              record.env_steps_target > 0
                  ? std::max<double>(0, record.env_steps_target - t.transitions) *
                        t.seconds_per_env_step
                  : std::max(0, record.episodes_target - t.episodes) * t.seconds_per_episode;
          p.set_eta_s(RunEtaSeconds(work_s, SessionSeconds(record.run_id), record.wall_cap_s));
          p.set_newest_checkpoint(t.newest_checkpoint);
          p.set_message(record.message);
          if (!writer->Write(p)) return absl::CancelledError("the watcher went away");
          if (record.state != RunState::kRunning) return absl::OkStatus();
          absl::MutexLock lock(&mu_);
          ended_.WaitWithTimeout(&mu_, absl::Seconds(interval));
          if (context->IsCancelled()) return absl::CancelledError("the watcher went away");
        }
      });
}

grpc::Status LearnerServiceImpl::GetRun(grpc::ServerContext* context,
                                        const v1::GetRunRequest* request, v1::Run* reply) {
  return GuardedCall(
      "GetRun", options_.tokens, *context, [&](const std::string& token) -> absl::Status {
        ASSIGN_OR_RETURN(RunRecord record, OwnedRun(request->run_id(), OwnerOf(token)));
        return Fill(record, reply);
      });
}

grpc::Status LearnerServiceImpl::ListRuns(grpc::ServerContext* context, const v1::ListRunsRequest*,
                                          v1::ListRunsResponse* reply) {
  return GuardedCall("ListRuns", options_.tokens, *context,
                     [&](const std::string& token) -> absl::Status {
                       const std::string owner = OwnerOf(token);
                       for (const RunRecord& r : store_->List()) {
                         if (r.owner == owner) RETURN_IF_ERROR(Fill(r, reply->add_runs()));
                       }
                       return absl::OkStatus();
                     });
}

grpc::Status LearnerServiceImpl::StopRun(grpc::ServerContext* context,
                                         const v1::StopRunRequest* request, v1::Run* reply) {
  return GuardedCall(
      "StopRun", options_.tokens, *context, [&](const std::string& token) -> absl::Status {
        ASSIGN_OR_RETURN(RunRecord record, OwnedRun(request->run_id(), OwnerOf(token)));
        {
          absl::MutexLock lock(&mu_);
          if (running_.count(record.run_id) == 0) {
            return absl::FailedPreconditionError(absl::StrCat("run_id: run ", record.run_id, " is ",
                                                              RunStateName(record.state),
                                                              ", not running"));
          }
          stopping_.insert(record.run_id);
          // train checkpoints, then exits; a run still starting gets the signal
          // once its pid is known.
          const absl::Time deadline = absl::Now() + absl::Seconds(options_.stop_timeout_s);
          bool signalled = false;
          for (;;) {
            auto it = running_.find(record.run_id);
            if (it == running_.end()) break;
            if (!signalled && it->second > 0) signalled = children_->Signal(it->second, SIGTERM);
            const bool timed_out = ended_.WaitWithDeadline(
                &mu_, std::min(deadline, absl::Now() + absl::Milliseconds(100)));
            if (timed_out && absl::Now() >= deadline) {
              return absl::DeadlineExceededError(absl::StrCat(
                  "run ", record.run_id, " did not stop within ", options_.stop_timeout_s, " s"));
            }
          }
        }
        ASSIGN_OR_RETURN(record, store_->Get(request->run_id()));
        return Fill(record, reply);
      });
}

grpc::Status LearnerServiceImpl::ResumeRun(grpc::ServerContext* context,
                                           const v1::ResumeRunRequest* request, v1::Run* reply) {
  return GuardedCall(
      "ResumeRun", options_.tokens, *context, [&](const std::string& token) -> absl::Status {
        ASSIGN_OR_RETURN(RunRecord record, OwnedRun(request->run_id(), OwnerOf(token)));
        {
          absl::MutexLock lock(&mu_);
          if (running_.count(record.run_id) > 0 || record.state == RunState::kRunning) {
            return absl::FailedPreconditionError(
                absl::StrCat("run_id: run ", record.run_id, " is running"));
          }
        }
        if (record.state == RunState::kFinished) {
          return absl::FailedPreconditionError(
              absl::StrCat("run_id: run ", record.run_id, " has finished its episodes"));
        }
        if (ReadRunTally(store_->RunDir(record.run_id)).newest_checkpoint.empty()) {
          return absl::FailedPreconditionError(absl::StrCat(
              "run_id: run ", record.run_id, " has no checkpoint yet (start a new run instead)"));
        }
        RETURN_IF_ERROR(TakeRunSlot(record.owner, record.workers));
        RETURN_IF_ERROR(Launch(record, /*resume=*/true));
        ASSIGN_OR_RETURN(record, store_->Get(request->run_id()));
        return Fill(record, reply);
      });
}

grpc::Status LearnerServiceImpl::DeleteRun(grpc::ServerContext* context,
                                           const v1::DeleteRunRequest* request,
                                           v1::DeleteRunResponse*) {
  return GuardedCall(
      "DeleteRun", options_.tokens, *context, [&](const std::string& token) -> absl::Status {
        ASSIGN_OR_RETURN(RunRecord record, OwnedRun(request->run_id(), OwnerOf(token)));
        absl::MutexLock lock(&mu_);
        if (running_.count(record.run_id) > 0) {
          return absl::FailedPreconditionError(
              absl::StrCat("run_id: run ", record.run_id, " is running (StopRun first)"));
        }
        if (evaluating_.count(record.run_id) > 0) {
          return absl::FailedPreconditionError(absl::StrCat(
              "run_id: run ", record.run_id, " is being evaluated (delete it once Evaluate ends)"));
        }
        return store_->Remove(record.run_id);
      });
}

void LearnerServiceImpl::StopAll() {
  absl::MutexLock lock(&mu_);
  service_stopping_ = true;
  for (const auto& [id, pid] : running_) {
    if (pid > 0) children_->Signal(pid, SIGTERM);
  }
  const absl::Time deadline = absl::Now() + absl::Seconds(options_.stop_timeout_s);
  while (!running_.empty()) {
    if (ended_.WaitWithDeadline(&mu_, deadline)) break;
  }
}

}  // namespace auvhunt::server
