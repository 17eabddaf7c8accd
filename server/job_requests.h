// The learner service's requests turned into the command lines of its jobs
// (`auvhunt train`, `auvhunt eval`), and the jobs' errors turned back into
// messages about the request's fields.
#ifndef AUVHUNT_SERVER_JOB_REQUESTS_H_
#define AUVHUNT_SERVER_JOB_REQUESTS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "auvhunt/v1/learner.pb.h"
#include "geometry/layout.h"
#include "runs/run_spec.h"
#include "server/run_store.h"

namespace auvhunt::server {

// OK when `name` is a shipped scenario or a gen:SEED:COUNT set (the set's
// numbers are checked by the job); INVALID_ARGUMENT naming `field` for
// anything that could name a server path, NOT_FOUND for an unknown scenario.
absl::Status CheckScenarioName(const std::string& field, const std::string& name);

// The `auvhunt train` flags (without dashes) a request may give through
// `options`, and those it may not: between them, every flag of `train`.
std::vector<std::string> TakenTrainOptions();
std::vector<std::string> RefusedTrainOptions();

// The `auvhunt train` flags of a request, without --out: its fields, then
// its options (sorted by name; "" = a flag without a value). `scenario_arg`
// is what --scenario gets (the name, or the path of the layout_json's file);
// `demos_dir` and `curricula_dir` hold the uploaded demo files and ladders
// (options["curriculum"] is "capture" or an uploaded ladder's name).
// INVALID_ARGUMENT naming the field (options[NAME] for an option), NOT_FOUND
// for a demo file or ladder not uploaded.
absl::StatusOr<std::vector<std::string>> TrainArgs(const v1::StartRunRequest& request,
                                                   const std::string& scenario_arg,
                                                   const std::string& demos_dir,
                                                   const std::string& curricula_dir);

// The run spec of a request given by its fields and options: their `train`
// flags (TrainArgs) resolved in-process by the library `train` uses
// (clients/cli/train_flags.h), no child process. The scenario of a
// layout_json request is "layout_json" until the caller writes the layout
// into the run's folder. `remote`: the run steps its episodes on the
// service's world servers. Errors name the request's field (options[NAME]
// for an option).
absl::StatusOr<runs::RunSpec> RequestFlagsRunSpec(const v1::StartRunRequest& request,
                                                  const std::string& demos_dir,
                                                  const std::string& curricula_dir, bool remote);

// OK when the demo file of `spec` (stack.demos, a path; none: OK) was
// recorded in the episodes `spec` trains in on `layout` (hunters,
// observation, channel); else INVALID_ARGUMENT naming `field` and the first
// difference.
absl::Status CheckDemosFitRun(const runs::RunSpec& spec, const geometry::Layout& layout,
                              const std::string& field);

// The run spec of a request's run_spec_json, parsed and checked in-process
// (runs::RunSpec::Validate, no child process): every other field of the
// request but the spec must be empty; the scenario must be a shipped name or
// a gen:SEED:COUNT set; stack.demos a demo file uploaded to `demos_dir`,
// rewritten to its path there. INVALID_ARGUMENT naming the spec's dotted
// field ("run_spec_json.learner.sac.hidden: ..."), NOT_FOUND for a demo file
// or scenario that is not there.
absl::StatusOr<runs::RunSpec> RequestRunSpec(const v1::StartRunRequest& request,
                                             const std::string& demos_dir);

// The `auvhunt demos` flags of a request, --out `out_path` included.
// INVALID_ARGUMENT naming the field (options[NAME] for an option).
absl::StatusOr<std::vector<std::string>> DemosArgs(const v1::RecordDemosRequest& request,
                                                   const std::string& out_path);

// Whether `name` can be a file name in the demos folder: [A-Za-z0-9._-]+,
// not starting with '.'.
bool IsDemoFileName(const std::string& name);

// The whole of a job's file (log, progress, summary, policy file); "" when
// it cannot be read.
std::string ReadWholeFile(const std::string& path);

// What went wrong, from a job's log: its last "auvhunt CMD: MESSAGE" line's
// MESSAGE, else its first line (a flag parse error), else "".
std::string ErrorLine(const std::string& log_path);

// A run's ETA in seconds: `work_s`, what is left of its budget at its recent
// rate, cut to what is left of its session's cap `wall_cap_s` (0: none)
// after `session_s` seconds of the session.
double RunEtaSeconds(double work_s, double session_s, double wall_cap_s);

// A train error about a flag ("--critic: ...") as one about the request's
// field it came from ("options[critic]: ...", "algorithm: ...").
std::string AsFieldError(const std::string& message);

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_JOB_REQUESTS_H_
