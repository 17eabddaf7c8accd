// The gRPC LearnerService: training runs and evaluations as jobs. A run is
// `auvhunt train` in a child process (one core, its own failures), in the
// run folder of a RunStore; an evaluation is `auvhunt eval` in one. Every
// request is validated before anything starts (its bearer token first, when
// the server takes tokens), the same setup rules as the CLI through
// `auvhunt train --check`; no exception leaves a handler.
#ifndef AUVHUNT_SERVER_LEARNER_SERVICE_H_
#define AUVHUNT_SERVER_LEARNER_SERVICE_H_

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "auvhunt/v1/learner.grpc.pb.h"
#include "proto/credentials.h"
#include "proto/security.h"
#include "runs/run_spec.h"
#include "server/child_processes.h"
#include "server/run_store.h"

namespace auvhunt::server {

struct LearnerServiceOptions {
  std::string auvhunt_binary;           // the `auvhunt` command the jobs run
  std::string worlds;                   // world servers ADDR[,ADDR] ("" = embedded worlds)
  wire::ClientSecurity world_security;  // how the jobs reach them
  int max_runs = 2;                     // training runs at once (past it RESOURCE_EXHAUSTED)
  // Each owner's share of them (a caller's bearer token; callers without
  // tokens are one owner): 0 = none of its own. auvhunt-learner sets 1 when
  // it has tokens (--max-runs-per-token).
  int max_runs_per_token = 0;
  int max_evaluations = 2;                      // evaluations at once
  double stop_timeout_s = 300.0;                // StopRun's wait for the checkpoint
  double demos_timeout_s = 3600.0;              // a RecordDemos job
  int64_t max_upload_bytes = int64_t{1} << 30;  // one demo file
  wire::TokenCheck tokens;  // bearer tokens every call must carry (none = no check)
};

class LearnerServiceImpl final : public v1::LearnerService::Service {
 public:
  // `store` (opened) and `children` must outlive the service.
  LearnerServiceImpl(RunStore* store, ChildProcesses* children, LearnerServiceOptions options);

  grpc::Status StartRun(grpc::ServerContext*, const v1::StartRunRequest*, v1::Run*) override;
  grpc::Status WatchRun(grpc::ServerContext*, const v1::WatchRunRequest*,
                        grpc::ServerWriter<v1::RunProgress>*) override;
  grpc::Status GetRun(grpc::ServerContext*, const v1::GetRunRequest*, v1::Run*) override;
  grpc::Status ListRuns(grpc::ServerContext*, const v1::ListRunsRequest*,
                        v1::ListRunsResponse*) override;
  grpc::Status StopRun(grpc::ServerContext*, const v1::StopRunRequest*, v1::Run*) override;
  grpc::Status ResumeRun(grpc::ServerContext*, const v1::ResumeRunRequest*, v1::Run*) override;
  grpc::Status DeleteRun(grpc::ServerContext*, const v1::DeleteRunRequest*,
                         v1::DeleteRunResponse*) override;
  grpc::Status Evaluate(grpc::ServerContext*, const v1::EvaluateRequest*,
                        grpc::ServerWriter<v1::EvaluateProgress>*) override;
  grpc::Status ExportPolicy(grpc::ServerContext*, const v1::ExportPolicyRequest*,
                            v1::ExportPolicyResponse*) override;
  grpc::Status UploadDemos(grpc::ServerContext*, grpc::ServerReader<v1::UploadDemosChunk>*,
                           v1::UploadDemosResponse*) override;
  grpc::Status RecordDemos(grpc::ServerContext*, const v1::RecordDemosRequest*,
                           v1::UploadDemosResponse*) override;
  grpc::Status UploadCurriculum(grpc::ServerContext*, const v1::UploadCurriculumRequest*,
                                v1::UploadCurriculumResponse*) override;

  // Asks every running run to checkpoint and stop (the service is ending);
  // they are recorded as interrupted, so ResumeRun continues them.
  void StopAll();

 private:
  // Starts `record`'s training process (`resume`: from its checkpoint) and
  // records it as running. The caller holds a slot (slots_).
  absl::Status Launch(RunRecord record, bool resume);
  // What a new run is besides its spec: who starts it, what its record calls
  // the scenario, and the layout a layout_json request gives (written into
  // the run's folder, the spec's scenario set to that file).
  struct NewRun {
    std::string owner, scenario_label, layout_json;
    int workers = 0;  // the request's data-parallel ranks (0 = 1)
  };
  // OK when every world server of the service answers within
  // kWorldProbeSeconds; else UNAVAILABLE naming the address.
  absl::Status ProbeWorlds() const;
  // Writes `spec` into a new run's folder (run_spec.json) and starts
  // `train --run-spec` on it with the service's world flags. The run's budget
  // and cap are the spec's.
  absl::Status LaunchRunSpec(runs::RunSpec spec, const NewRun& run, v1::Run* reply);
  // StartRun of a request given by fields and options: their flags resolved
  // into a spec in-process (RequestFlagsRunSpec), its demo file checked
  // against the run's episodes, then LaunchRunSpec. No child process runs
  // before the run's own.
  absl::Status StartRunFromFields(const v1::StartRunRequest& request, const std::string& owner,
                                  v1::Run* reply);
  // StartRun of a request with run_spec_json: the spec checked in-process
  // (RequestRunSpec), then LaunchRunSpec.
  absl::Status StartRunFromSpec(const v1::StartRunRequest& request, const std::string& owner,
                                v1::Run* reply);
  // The child's end: the run's state from its exit and its files.
  void RunEnded(const std::string& run_id, ChildExit exit);
  // The run `run_id` if `owner` (OwnerOf a token) started it, else NOT_FOUND:
  // other owners' runs do not exist for a caller.
  absl::StatusOr<RunRecord> OwnedRun(const std::string& run_id, const std::string& owner) const;
  // A run slot of `owner` for a new or resumed run, RESOURCE_EXHAUSTED past
  // max_runs or the owner's max_runs_per_token.
  // `slots` of them: a run of W data-parallel ranks takes W.
  absl::Status TakeRunSlot(const std::string& owner, int slots = 1);
  void ReleaseRunSlot(const std::string& owner, int slots = 1);
  void ReleaseRunSlotLocked(const std::string& owner, int slots = 1)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Seconds since the run's current session started (0: not running).
  double SessionSeconds(const std::string& run_id) ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status Fill(const RunRecord& record, v1::Run* run) const;
  std::vector<std::string> WorldFlags() const;
  // A slot for an evaluation or a demos job, RESOURCE_EXHAUSTED past
  // max_evaluations; a JobSlot gives it back when it goes.
  absl::Status TakeJobSlot();
  class JobSlot {
   public:
    explicit JobSlot(LearnerServiceImpl* service) : service_(service) {}
    ~JobSlot();
    JobSlot(const JobSlot&) = delete;
    JobSlot& operator=(const JobSlot&) = delete;

   private:
    LearnerServiceImpl* service_;
  };
  // An evaluation's job, as validated from its request.
  struct EvaluationJob {
    std::string protocol, scenario;
    int episodes = 0;
    std::string run_id;          // the run evaluated ("" for uploaded actors)
    std::string folder;          // what `auvhunt eval --checkpoint` gets
    std::filesystem::path work;  // its progress, summary and log
  };
  // Validates `request` and sets its job up (the uploaded actors written);
  // on success the job holds a job slot, which RunEvaluation gives back.
  absl::Status PrepareEvaluation(const v1::EvaluateRequest* request, const std::string& owner,
                                 EvaluationJob* job);
  // Runs the job's `auvhunt eval`, streaming its progress and then its summary.
  absl::Status RunEvaluation(const EvaluationJob& job, grpc::ServerContext* context,
                             grpc::ServerWriter<v1::EvaluateProgress>* writer);

  RunStore* store_;
  ChildProcesses* children_;
  const LearnerServiceOptions options_;
  absl::Mutex mu_;
  absl::CondVar ended_;                                          // a run's process ended
  int run_slots_ ABSL_GUARDED_BY(mu_) = 0;                       // runs running or being set up
  std::map<std::string, int> owner_slots_ ABSL_GUARDED_BY(mu_);  // the same, by owner
  int evaluations_ ABSL_GUARDED_BY(mu_) = 0;                     // evaluations running
  int uploads_ ABSL_GUARDED_BY(mu_) = 0;                         // upload ids handed out
  std::map<std::string, pid_t> running_ ABSL_GUARDED_BY(mu_);    // run id → its process
  std::set<std::string> stopping_ ABSL_GUARDED_BY(mu_);          // runs asked to stop by StopRun
  // Runs an Evaluate reads, with how many (DeleteRun waits for them to end).
  std::map<std::string, int> evaluating_ ABSL_GUARDED_BY(mu_);
  bool service_stopping_ ABSL_GUARDED_BY(mu_) = false;
  // When each running run's current session started (its ETA's cap).
  std::map<std::string, absl::Time> launched_ ABSL_GUARDED_BY(mu_);
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_LEARNER_SERVICE_H_
