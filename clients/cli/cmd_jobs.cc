// `auvhunt jobs`: training runs and evaluations on an auvhunt-learner
// service (docs/learner_service.md). `jobs start` takes the flags of
// `auvhunt train`; a local layout file or demo file is sent to the service.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "auvhunt/v1/learner.grpc.pb.h"
#include "clients/cli/commands.h"
#include "clients/cli/policy_flags.h"
#include "clients/cli/server_flags.h"
#include "proto/credentials.h"
#include "server/job_requests.h"

namespace auvhunt::cli {
namespace {
namespace fs = std::filesystem;

struct JobsOptions {
  std::string learner = "127.0.0.1:50052";
  wire::ClientSecurity security;
  std::string run_id;
  bool watch = false;
  double interval_s = 2.0;
  // eval
  std::string actors;  // a local exported-actors folder instead of a run id
  std::string scenario = "test-a";
  std::string protocol = "frozen";
  int episodes = 1000;
  // export
  std::string out;
  // upload-demos, record-demos
  std::string file;
  std::string name;
  std::string policy = "scripted-v2";  // the best hunters, as demos' default
};

// A service message in the words of this command: its RPCs as the `jobs`
// commands that call them, `options[flag]` as `--flag`.
std::string InCliWords(const std::string& message) {
  static constexpr std::pair<const char*, const char*> kRpcs[] = {
      {"StartRun", "`auvhunt jobs start`"},
      {"StopRun", "`auvhunt jobs stop`"},
      {"ResumeRun", "`auvhunt jobs resume`"},
      {"DeleteRun", "`auvhunt jobs delete`"},
      {"ExportPolicy", "`auvhunt jobs export`"},
      {"UploadDemos", "`auvhunt jobs upload-demos`"},
      {"UploadCurriculum", "`auvhunt jobs upload-curriculum`"}};
  std::string out;
  for (size_t i = 0; i < message.size();) {
    bool replaced = false;
    for (const auto& [rpc, command] : kRpcs) {
      const size_t n = std::strlen(rpc);
      if (message.compare(i, n, rpc) == 0 &&
          (i + n == message.size() || !std::isalnum(static_cast<unsigned char>(message[i + n])))) {
        out += command;
        i += n;
        replaced = true;
        break;
      }
    }
    if (replaced) continue;
    if (message.compare(i, 8, "options[") == 0) {
      const size_t end = message.find(']', i + 8);
      if (end != std::string::npos) {
        out += "--" + message.substr(i + 8, end - i - 8);
        i = end + 1;
        continue;
      }
    }
    out += message[i++];
  }
  return out;
}

int Fail(const std::string& what, const std::string& message) {
  std::fprintf(stderr, "auvhunt jobs %s: %s\n", what.c_str(), InCliWords(message).c_str());
  return 2;
}

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE: is auvhunt-learner running there?";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    default:
      return "error";
  }
}

int Fail(const std::string& what, const grpc::Status& status) {
  return Fail(what, absl::StrCat(status.error_message(), " (", CodeName(status.error_code()), ")"));
}

std::unique_ptr<v1::LearnerService::Stub> Connect(const JobsOptions& opt, std::string* error) {
  auto channel = wire::OpenChannel(opt.learner, opt.security);
  if (!channel.ok()) {
    *error = std::string(channel.status().message());
    return nullptr;
  }
  return v1::LearnerService::NewStub(*channel);
}

const char* StateName(v1::RunState s) {
  switch (s) {
    case v1::RUN_STATE_RUNNING:
      return "running";
    case v1::RUN_STATE_FINISHED:
      return "finished";
    case v1::RUN_STATE_STOPPED:
      return "stopped";
    case v1::RUN_STATE_FAILED:
      return "failed";
    case v1::RUN_STATE_INTERRUPTED:
      return "interrupted";
    default:
      return "unknown";
  }
}

void PrintRun(const v1::Run& r) {
  // A budget in env-steps (MAPPO) shows as episodes done, of no fixed number.
  const std::string target = r.env_steps_target() > 0
                                 ? absl::StrFormat("%.1f M env-steps", r.env_steps_target() / 1e6)
                                 : absl::StrCat(r.episodes_target());
  std::printf("%s  %-11s  %s on %s  %d/%s episodes  checkpoint %s%s%s\n", r.run_id().c_str(),
              StateName(r.state()), r.algorithm().c_str(), r.scenario().c_str(), r.episodes(),
              target.c_str(), r.newest_checkpoint().empty() ? "-" : r.newest_checkpoint().c_str(),
              r.message().empty() ? "" : "  ", InCliWords(r.message()).c_str());
  std::fflush(stdout);  // before the progress lines on stderr, also when piped
}

std::string ReadLocal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Sends a local demo file; its name on the service.
grpc::Status Upload(v1::LearnerService::Stub* stub, const std::string& path,
                    const std::string& name, v1::UploadDemosResponse* reply) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return grpc::Status(grpc::StatusCode::NOT_FOUND, "--demos: cannot read " + path);
  grpc::ClientContext context;
  auto writer = stub->UploadDemos(&context, reply);
  std::vector<char> buffer(size_t{2} << 20);
  bool first = true;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto got = in.gcount();
    if (got <= 0 && !first) break;
    v1::UploadDemosChunk chunk;
    if (first) chunk.set_name(name);
    chunk.set_data(buffer.data(), static_cast<size_t>(got));
    first = false;
    if (!writer->Write(chunk)) break;
  }
  writer->WritesDone();
  return writer->Finish();
}

// The flags of `auvhunt train` given to `jobs start`, as a StartRunRequest.
// Local files (a layout for --scenario, a demo file for --demos) are read
// here; `*demo_path` is the demo file to upload first.
std::string FillStartRequest(const std::vector<std::string>& args, v1::StartRunRequest* r,
                             std::string* demo_path) {
  for (size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    if (flag.rfind("--", 0) != 0) return absl::StrCat("\"", flag, "\" is not a flag of train");
    flag = flag.substr(2);
    std::string value;
    const auto eq = flag.find('=');
    if (eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    } else if (i + 1 < args.size() && (args[i + 1].rfind("-", 0) != 0 ||
                                       (args[i + 1].size() > 1 &&
                                        (std::isdigit(args[i + 1][1]) || args[i + 1][1] == '.')))) {
      value = args[++i];
    }
    if (flag == "algo") {
      r->set_algorithm(value);
    } else if (flag == "scenario") {
      std::error_code ec;
      if (fs::is_regular_file(value, ec)) {
        r->set_layout_json(ReadLocal(value));
      } else {
        r->set_scenario(value);
      }
    } else if (flag == "preset") {
      r->set_preset(value);
    } else if (flag == "seed") {
      r->set_seed(std::strtoull(value.c_str(), nullptr, 10));
    } else if (flag == "episodes") {
      r->set_episodes(std::atoi(value.c_str()));
    } else if (flag == "workers") {
      r->set_workers(std::atoi(value.c_str()));
    } else if (flag == "demos") {
      std::error_code ec;
      if (fs::is_regular_file(value, ec)) {
        *demo_path = value;
        r->set_demos(fs::path(value).filename().string());
      } else {
        r->set_demos(value);
      }
    } else {
      (*r->mutable_options())[flag] = value;
    }
  }
  if (r->scenario().empty() && r->layout_json().empty()) r->set_scenario("training");
  return "";
}

// Prints the run's progress until it ends; 0 unless it failed.
int Watch(v1::LearnerService::Stub* stub, const JobsOptions& opt, const std::string& run_id) {
  grpc::ClientContext context;
  v1::WatchRunRequest request;
  request.set_run_id(run_id);
  request.set_interval_s(opt.interval_s);
  auto reader = stub->WatchRun(&context, request);
  v1::RunProgress p;
  v1::RunState last = v1::RUN_STATE_UNSPECIFIED;
  while (reader->Read(&p)) {
    last = p.state();
    // With a curriculum: its level and the recent captures at easier levels.
    const std::string level = p.level() >= 0
                                  ? absl::StrFormat(" | level %d (captured at a level %.2f)",
                                                    p.level(), p.recent_level_success())
                                  : "";
    std::fprintf(stderr,
                 "  %s %s: episode %d/%s | %lld transitions | %lld updates | success(last %d) "
                 "%.2f%s | reward/step %.3f | %.0f updates/s | ETA %.0f s%s%s\n",
                 run_id.c_str(), StateName(p.state()), p.episode(),
                 p.env_steps_target() > 0
                     ? absl::StrFormat("(%.1f M env-steps)", p.env_steps_target() / 1e6).c_str()
                     : absl::StrCat(p.episodes_target()).c_str(),
                 static_cast<long long>(p.transitions()), static_cast<long long>(p.updates()),
                 p.recent_episodes(), p.recent_success(), level.c_str(), p.recent_reward_per_step(),
                 p.updates_per_s(), p.eta_s(), p.message().empty() ? "" : " | ",
                 InCliWords(p.message()).c_str());
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return Fail("watch", status);
  return last == v1::RUN_STATE_FAILED ? 1 : 0;
}

int RunStart(const JobsOptions& opt, const std::vector<std::string>& train_args) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("start", error);
  v1::StartRunRequest request;
  std::string demo_path;
  error = FillStartRequest(train_args, &request, &demo_path);
  if (!error.empty()) return Fail("start", error);
  if (!demo_path.empty()) {
    v1::UploadDemosResponse uploaded;
    const grpc::Status s = Upload(stub.get(), demo_path, request.demos(), &uploaded);
    if (!s.ok()) return Fail("start", s);
  }
  grpc::ClientContext context;
  v1::Run run;
  const grpc::Status s = stub->StartRun(&context, request, &run);
  if (!s.ok()) return Fail("start", s);
  PrintRun(run);
  return opt.watch ? Watch(stub.get(), opt, run.run_id()) : 0;
}

// One of the unary run calls (get, stop, resume) and its printed answer.
template <typename Request, typename Call>
int RunUnary(const JobsOptions& opt, const char* what, Call call) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail(what, error);
  Request request;
  request.set_run_id(opt.run_id);
  grpc::ClientContext context;
  v1::Run run;
  const grpc::Status s = call(stub.get(), &context, request, &run);
  if (!s.ok()) return Fail(what, s);
  PrintRun(run);
  return opt.watch ? Watch(stub.get(), opt, run.run_id()) : 0;
}

int RunDelete(const JobsOptions& opt) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("delete", error);
  v1::DeleteRunRequest request;
  request.set_run_id(opt.run_id);
  grpc::ClientContext context;
  v1::DeleteRunResponse reply;
  const grpc::Status s = stub->DeleteRun(&context, request, &reply);
  if (!s.ok()) return Fail("delete", s);
  std::printf("%s deleted\n", opt.run_id.c_str());
  return 0;
}

int RunList(const JobsOptions& opt) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("list", error);
  grpc::ClientContext context;
  v1::ListRunsResponse reply;
  const grpc::Status s = stub->ListRuns(&context, v1::ListRunsRequest(), &reply);
  if (!s.ok()) return Fail("list", s);
  if (reply.runs().empty()) std::printf("no runs\n");
  for (const auto& r : reply.runs()) PrintRun(r);
  return 0;
}

int RunEval(const JobsOptions& opt) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("eval", error);
  v1::EvaluateRequest request;
  if (!opt.actors.empty()) {
    const fs::path dir(opt.actors);
    request.mutable_actors()->set_actors_json(ReadLocal((dir / "actors.json").string()));
    request.mutable_actors()->set_actors_bin(ReadLocal((dir / "actors.bin").string()));
    request.mutable_actors()->set_state_json(ReadLocal((dir / "state.json").string()));
  } else {
    request.set_run_id(opt.run_id);
  }
  request.set_scenario(opt.scenario);
  request.set_protocol(opt.protocol);
  request.set_episodes(opt.episodes);
  grpc::ClientContext context;
  auto reader = stub->Evaluate(&context, request);
  v1::EvaluateProgress p;
  v1::EvaluationSummary summary;
  auto last_print = std::chrono::steady_clock::now();
  while (reader->Read(&p)) {
    if (p.has_summary()) summary = p.summary();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_print > std::chrono::seconds(2)) {
      last_print = now;
      std::fprintf(stderr, "  %d/%d episodes\n", p.episodes_done(), p.episodes());
    }
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok()) return Fail("eval", s);
  for (const auto& note : summary.notes()) std::fprintf(stderr, "note: %s\n", note.c_str());
  std::printf("checkpoint %s, scenario %s, protocol %s\n", summary.description().c_str(),
              summary.scenario_name().c_str(), summary.protocol().c_str());
  std::printf("%s", summary.table().c_str());
  return 0;
}

int RunExport(const JobsOptions& opt) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("export", error);
  v1::ExportPolicyRequest request;
  request.set_run_id(opt.run_id);
  grpc::ClientContext context;
  v1::ExportPolicyResponse reply;
  const grpc::Status s = stub->ExportPolicy(&context, request, &reply);
  if (!s.ok()) return Fail("export", s);
  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec) return Fail("export", absl::StrCat("--out: ", opt.out, ": ", ec.message()));
  for (const auto& f : reply.files()) {
    const fs::path name = fs::path(f.name()).filename();  // never outside --out
    std::ofstream out(fs::path(opt.out) / name, std::ios::binary);
    out.write(f.content().data(), static_cast<std::streamsize>(f.content().size()));
    if (!out) return Fail("export", absl::StrCat("--out: cannot write ", name.string()));
  }
  std::printf("%d files of %s in %s%s\n", reply.files_size(), opt.run_id.c_str(), opt.out.c_str(),
              reply.needs_torch() ? " (its learned predictor needs torch to run)" : "");
  return 0;
}

int RunUploadDemos(const JobsOptions& opt) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("upload-demos", error);
  v1::UploadDemosResponse reply;
  const std::string name = opt.name.empty() ? fs::path(opt.file).filename().string() : opt.name;
  const grpc::Status s = Upload(stub.get(), opt.file, name, &reply);
  if (!s.ok()) return Fail("upload-demos", s);
  std::printf("%s: %lld bytes\n", reply.name().c_str(), static_cast<long long>(reply.bytes()));
  return 0;
}

// `jobs upload-curriculum FILE`: a ladder file (`train --curriculum FILE`).
int RunUploadCurriculum(const JobsOptions& opt) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("upload-curriculum", error);
  std::ifstream in(opt.file, std::ios::binary);
  if (!in) return Fail("upload-curriculum", absl::StrCat(opt.file, ": cannot read"));
  std::ostringstream text;
  text << in.rdbuf();
  v1::UploadCurriculumRequest request;
  request.set_name(opt.name.empty() ? fs::path(opt.file).filename().string() : opt.name);
  request.set_ladder_json(text.str());
  v1::UploadCurriculumResponse reply;
  grpc::ClientContext context;
  const grpc::Status s = stub->UploadCurriculum(&context, request, &reply);
  if (!s.ok()) return Fail("upload-curriculum", s);
  std::printf("%s: %d levels (a run names it: --curriculum %s)\n", reply.name().c_str(),
              reply.levels(), reply.name().c_str());
  return 0;
}

// `jobs record-demos NAME`: the flags of `auvhunt demos` (without --out).
int RunRecordDemos(const JobsOptions& opt, const std::vector<std::string>& demos_args) {
  std::string error;
  auto stub = Connect(opt, &error);
  if (!stub) return Fail("record-demos", error);
  v1::RecordDemosRequest request;
  request.set_name(opt.name);
  request.set_policy(opt.policy);
  request.set_scenario(opt.scenario);
  request.set_episodes(opt.episodes);
  for (size_t i = 0; i < demos_args.size(); ++i) {
    const std::string& flag = demos_args[i];
    if (flag.rfind("--", 0) != 0) {
      return Fail("record-demos", absl::StrCat("\"", flag, "\" is not a flag of demos"));
    }
    std::string value;
    if (i + 1 < demos_args.size() && demos_args[i + 1].rfind("--", 0) != 0) {
      value = demos_args[++i];
    }
    (*request.mutable_options())[flag.substr(2)] = value;
  }
  grpc::ClientContext context;
  v1::UploadDemosResponse reply;
  const grpc::Status s = stub->RecordDemos(&context, request, &reply);
  if (!s.ok()) return Fail("record-demos", s);
  std::printf("%s: %lld bytes\n", reply.name().c_str(), static_cast<long long>(reply.bytes()));
  return 0;
}

// --learner and its security flags on `command`.
void AddLearnerFlags(CLI::App* command, JobsOptions* o) {
  command->add_option("--learner", o->learner, "the auvhunt-learner service ADDR")
      ->capture_default_str();
  AddServerSecurityFlags(command, &o->security);
}

// What `jobs start` passes on to `auvhunt train` on the service and what it
// refuses, from the service's own lists: the request's fields, then its
// options; what is refused as an option and is not a field stays here.
std::string JobsStartFooter() {
  const std::vector<std::string> fields = {"algo",     "scenario", "preset", "seed",
                                           "episodes", "demos",    "workers"};
  std::string passed, refused;
  for (const std::string& flag : fields) absl::StrAppend(&passed, " --", flag);
  for (const std::string& flag : server::TakenTrainOptions()) absl::StrAppend(&passed, " --", flag);
  for (const std::string& flag : server::RefusedTrainOptions()) {
    const bool field = std::find(fields.begin(), fields.end(), flag) != fields.end();
    if (!field && flag != "help" && flag != "h" && flag != "quiet" && flag != "q") {
      absl::StrAppend(&refused, " --", flag);
    }
  }
  return absl::StrCat("Passed on to `auvhunt train` on the service (see `auvhunt train --help`):",
                      passed, "\nRefused (server paths, or the service's own):", refused);
}

// `auvhunt jobs start`: the flags of `auvhunt train`, sent as a StartRun.
void AddJobsStartCommand(CLI::App* jobs, const std::shared_ptr<JobsOptions>& o, int* exit_code) {
  auto* start = jobs->add_subcommand(
      "start",
      "Start a run: the flags of `auvhunt train` (without --out); a local --scenario layout "
      "file or --demos file is sent to the service");
  AddLearnerFlags(start, o.get());
  start->add_flag("--watch", o->watch, "then print its progress until it ends");
  start->add_option("--interval", o->interval_s, "with --watch: seconds between lines")
      ->capture_default_str();
  start->allow_extras();
  start->footer(JobsStartFooter());
  start->callback([=]() { *exit_code = RunStart(*o, start->remaining()); });
}

// watch, list, get, stop, resume and delete: a run's life.
void AddRunCommands(CLI::App* jobs, const std::shared_ptr<JobsOptions>& o, int* exit_code) {
  auto* watch = jobs->add_subcommand("watch", "Print a run's progress until it ends");
  AddLearnerFlags(watch, o.get());
  watch->add_option("run_id", o->run_id, "the run")->required();
  watch->add_option("--interval", o->interval_s, "seconds between lines")->capture_default_str();
  watch->callback([=]() {
    std::string error;
    auto stub = Connect(*o, &error);
    *exit_code = stub ? Watch(stub.get(), *o, o->run_id) : Fail("watch", error);
  });

  auto* list = jobs->add_subcommand("list", "The service's runs, also those of earlier processes");
  AddLearnerFlags(list, o.get());
  list->callback([=]() { *exit_code = RunList(*o); });

  auto* get = jobs->add_subcommand("get", "One run's state");
  AddLearnerFlags(get, o.get());
  get->add_option("run_id", o->run_id, "the run")->required();
  get->callback([=]() {
    *exit_code = RunUnary<v1::GetRunRequest>(
        *o, "get", [](auto* stub, auto* c, auto& r, auto* run) { return stub->GetRun(c, r, run); });
  });

  auto* stop = jobs->add_subcommand("stop", "Checkpoint a run, then stop it");
  AddLearnerFlags(stop, o.get());
  stop->add_option("run_id", o->run_id, "the run")->required();
  stop->callback([=]() {
    *exit_code = RunUnary<v1::StopRunRequest>(
        *o, "stop",
        [](auto* stub, auto* c, auto& r, auto* run) { return stub->StopRun(c, r, run); });
  });

  auto* resume = jobs->add_subcommand("resume", "Continue a run from its newest checkpoint");
  AddLearnerFlags(resume, o.get());
  resume->add_option("run_id", o->run_id, "the run")->required();
  resume->add_flag("--watch", o->watch, "then print its progress until it ends");
  resume->add_option("--interval", o->interval_s, "with --watch: seconds between lines")
      ->capture_default_str();
  resume->callback([=]() {
    *exit_code = RunUnary<v1::ResumeRunRequest>(
        *o, "resume",
        [](auto* stub, auto* c, auto& r, auto* run) { return stub->ResumeRun(c, r, run); });
  });

  auto* del = jobs->add_subcommand(
      "delete", "Remove a run that is not running: its record and its files on the service");
  AddLearnerFlags(del, o.get());
  del->add_option("run_id", o->run_id, "the run")->required();
  del->callback([=]() { *exit_code = RunDelete(*o); });
}

// eval, export and the uploads: what goes to and comes from the service.
void AddFileCommands(CLI::App* jobs, const std::shared_ptr<JobsOptions>& o, int* exit_code) {
  auto* eval = jobs->add_subcommand(
      "eval", "Evaluate a run's actors (or a local exported-actors folder) on the service");
  AddLearnerFlags(eval, o.get());
  eval->add_option("run_id", o->run_id, "the run");
  eval->add_option("--actors", o->actors,
                   "a local folder of exported actors (actors.json, actors.bin, state.json: what "
                   "jobs export writes), evaluated frozen")
      ->excludes("run_id");
  eval->add_option("--scenario", o->scenario, "a shipped scenario or gen:SEED:COUNT")
      ->capture_default_str();
  eval->add_option("--protocol", o->protocol, "frozen | finetune")->capture_default_str();
  eval->add_option("--episodes", o->episodes, "episodes")->capture_default_str();
  eval->callback([=]() {
    *exit_code = o->run_id.empty() && o->actors.empty() ? Fail("eval", "give a run id or --actors")
                                                        : RunEval(*o);
  });

  auto* exp = jobs->add_subcommand(
      "export", "Fetch a run's exported actors (and a learned predictor's files) into --out");
  AddLearnerFlags(exp, o.get());
  exp->add_option("run_id", o->run_id, "the run")->required();
  exp->add_option("--out", o->out, "folder to write them to")->required();
  exp->callback([=]() { *exit_code = RunExport(*o); });

  auto* upload = jobs->add_subcommand("upload-demos", "Send a demo file to the service");
  AddLearnerFlags(upload, o.get());
  upload->add_option("file", o->file, "the demo file (auvhunt demos --out)")->required();
  upload->add_option("--name", o->name, "its name on the service (default: the file's)");
  upload->callback([=]() { *exit_code = RunUploadDemos(*o); });

  auto* ladder = jobs->add_subcommand(
      "upload-curriculum",
      "Send a curriculum ladder (the JSON of train --curriculum FILE) to the service; a run "
      "names it with --curriculum NAME");
  AddLearnerFlags(ladder, o.get());
  ladder->add_option("file", o->file, "the ladder file (docs/learner.md#curriculum)")->required();
  ladder->add_option("--name", o->name, "its name on the service (default: the file's)");
  ladder->callback([=]() { *exit_code = RunUploadCurriculum(*o); });

  auto* record = jobs->add_subcommand(
      "record-demos",
      "Record a demo file on the service (the flags of `auvhunt demos`, without --out)");
  AddLearnerFlags(record, o.get());
  record->add_option("name", o->name, "its name on the service")->required();
  ReadsEarlierPolicyNames(
      record->add_option("--policy", o->policy,
                         "a scripted variant or the OMPL hunters (ompl-v2, ompl-v1)"))
      ->capture_default_str();
  record->add_option("--scenario", o->scenario, "a shipped scenario or gen:SEED:COUNT")
      ->default_val("training");
  record->add_option("--episodes", o->episodes, "episodes")->default_val(200);
  record->allow_extras();
  record->callback([=]() { *exit_code = RunRecordDemos(*o, record->remaining()); });
}

}  // namespace

void AddJobsCommand(CLI::App* app, int* exit_code) {
  auto o = std::make_shared<JobsOptions>();
  auto* jobs =
      app->add_subcommand("jobs", "Training runs and evaluations on an auvhunt-learner service");
  jobs->require_subcommand(1);
  AddJobsStartCommand(jobs, o, exit_code);
  AddRunCommands(jobs, o, exit_code);
  AddFileCommands(jobs, o, exit_code);
}

}  // namespace auvhunt::cli
