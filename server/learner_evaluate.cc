// LearnerService's Evaluate, ExportPolicy and UploadDemos: what is done with
// a run's actors and with demo files.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/notification.h"
#include "common/atomic_file.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "learner/curriculum.h"
#include "nlohmann/json.hpp"
#include "server/guarded_call.h"
#include "server/job_requests.h"
#include "server/learner_service.h"

namespace auvhunt::server {
namespace fs = std::filesystem;
namespace {

// The largest ladder UploadCurriculum takes.
constexpr size_t kMaxLadderBytes = 64 * 1024;

// The last "auvhunt eval: " message of `log`, without its prefix.
std::string EvalError(const fs::path& log) {
  std::ifstream in(log);
  std::string line, found;
  while (std::getline(in, line)) {
    if (line.rfind("auvhunt eval: ", 0) == 0) found = line.substr(14);
  }
  return found.empty() ? "the evaluation failed (see the server's log)" : found;
}

absl::Status FillSummary(const nlohmann::json& j, v1::EvaluationSummary* s) {
  try {
    s->set_description(j.at("description").get<std::string>());
    s->set_scenario_name(j.at("scenario_name").get<std::string>());
    s->set_protocol(j.at("protocol").get<std::string>());
    s->set_episodes(j.at("episodes").get<int>());
    s->set_successes(j.at("successes").get<int>());
    s->set_success(j.at("success").get<double>());
    s->set_success_low(j.at("success_low").get<double>());
    s->set_success_high(j.at("success_high").get<double>());
    for (const auto& [name, count] : j.at("outcomes").items()) {
      (*s->mutable_outcomes())[name] = count.get<int>();
    }
    s->set_min_hunting_steps(j.at("min_hunting_steps").get<int>());
    s->set_mean_hunting_steps(j.at("mean_hunting_steps").get<double>());
    s->set_mean_steps_from_detection(j.at("mean_steps_from_detection").get<double>());
    s->set_mean_reward_per_step(j.at("mean_reward_per_step").get<double>());
    s->set_table(j.at("table").get<std::string>());
    for (const auto& n : j.at("notes")) s->add_notes(n.get<std::string>());
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("the evaluation's summary: ", e.what()));
  }
  return absl::OkStatus();
}

// Whether a checkpoint's file belongs to the exported policy: the actors,
// the checkpoint's state, and the learned predictor's networks and state
// (named after `predictor`, e.g. ssig_generator.pt).
bool IsPolicyFile(const fs::path& p, const std::string& predictor) {
  const std::string name = p.filename().string();
  return name == "actors.json" || name == "actors.bin" || name == "state.json" ||
         (!predictor.empty() && name.rfind(predictor + "_", 0) == 0 && p.extension() == ".pt");
}

// The run's newest checkpoint folder, FAILED_PRECONDITION before its first.
absl::StatusOr<fs::path> NewestCheckpoint(const RunStore& store, const std::string& run_id) {
  const RunTally t = ReadRunTally(store.RunDir(run_id));
  const fs::path dir = fs::path(store.RunDir(run_id)) / "checkpoints" / t.newest_checkpoint;
  if (t.newest_checkpoint.empty() || !fs::exists(dir / "actors.json")) {
    return absl::FailedPreconditionError(
        absl::StrCat("run_id: run ", run_id, " has no checkpoint yet"));
  }
  return dir;
}

}  // namespace

absl::Status LearnerServiceImpl::TakeJobSlot() {
  absl::MutexLock lock(&mu_);
  if (evaluations_ >= options_.max_evaluations) {
    return absl::ResourceExhaustedError(absl::StrCat("evaluations: ", evaluations_,
                                                     " jobs are running, the server's "
                                                     "--max-evaluations is ",
                                                     options_.max_evaluations));
  }
  ++evaluations_;
  return absl::OkStatus();
}

LearnerServiceImpl::JobSlot::~JobSlot() {
  absl::MutexLock lock(&service_->mu_);
  --service_->evaluations_;
}

absl::Status LearnerServiceImpl::PrepareEvaluation(const v1::EvaluateRequest* request,
                                                   const std::string& owner, EvaluationJob* job) {
  job->protocol = request->protocol().empty() ? "frozen" : request->protocol();
  if (job->protocol != "frozen" && job->protocol != "finetune") {
    return absl::InvalidArgumentError(
        absl::StrCat("protocol: unknown \"", job->protocol, "\" (frozen, finetune)"));
  }
  job->episodes = request->episodes() == 0 ? 1000 : request->episodes();
  if (job->episodes < 1 || job->episodes > 1000000) {
    return absl::InvalidArgumentError("episodes: must be in [1, 1000000] (0 = 1000)");
  }
  job->scenario = request->scenario().empty() ? "test-a" : request->scenario();
  RETURN_IF_ERROR(CheckScenarioName("scenario", job->scenario));
  {
    absl::MutexLock lock(&mu_);
    job->work =
        fs::path(store_->root()) / "evaluations" /
        absl::StrFormat("eval-%d-%d", static_cast<long long>(std::time(nullptr)), ++uploads_);
  }
  if (request->has_actors()) {
    if (job->protocol != "frozen") {
      return absl::InvalidArgumentError(
          "protocol: uploaded actors are evaluated frozen (finetune needs a run's "
          "checkpoint)");
    }
    const v1::ExportedActors& a = request->actors();
    if (a.actors_json().empty() || a.actors_bin().empty() || a.state_json().empty()) {
      return absl::InvalidArgumentError(
          "actors: actors_json, actors_bin and state_json are needed (ExportPolicy's files)");
    }
    job->folder = (job->work / "actors").string();
  } else {
    ASSIGN_OR_RETURN(RunRecord record, OwnedRun(request->run_id(), owner));
    RETURN_IF_ERROR(NewestCheckpoint(*store_, record.run_id).status());
    job->folder = store_->RunDir(record.run_id);
    absl::MutexLock lock(&mu_);
    if (job->protocol == "finetune" && running_.count(record.run_id) > 0) {
      return absl::FailedPreconditionError(absl::StrCat(
          "run_id: run ", record.run_id, " is running (fine-tune it once it has stopped)"));
    }
    // Held until Evaluate ends, so that DeleteRun leaves the run's files be.
    ++evaluating_[record.run_id];
    job->run_id = record.run_id;
  }
  std::error_code ec;
  fs::create_directories(request->has_actors() ? fs::path(job->folder) : job->work, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot make ", job->work.string(), ": ", ec.message()));
  }
  if (request->has_actors()) {
    RETURN_IF_ERROR(
        WriteFileAtomically(job->folder + "/actors.json", request->actors().actors_json()));
    RETURN_IF_ERROR(
        WriteFileAtomically(job->folder + "/actors.bin", request->actors().actors_bin()));
    RETURN_IF_ERROR(
        WriteFileAtomically(job->folder + "/state.json", request->actors().state_json()));
  }
  return TakeJobSlot();
}

absl::Status LearnerServiceImpl::RunEvaluation(const EvaluationJob& job,
                                               grpc::ServerContext* context,
                                               grpc::ServerWriter<v1::EvaluateProgress>* writer) {
  const JobSlot slot(this);
  ChildSpec spec;
  spec.argv = {options_.auvhunt_binary,
               "eval",
               "--checkpoint",
               job.folder,
               "--scenario",
               job.scenario,
               "--protocol",
               job.protocol,
               "--episodes",
               std::to_string(job.episodes),
               "--progress-file",
               (job.work / "progress.json").string(),
               "--summary-json",
               (job.work / "summary.json").string()};
  const std::vector<std::string> worlds = WorldFlags();
  spec.argv.insert(spec.argv.end(), worlds.begin(), worlds.end());
  spec.log_file = (job.work / "eval.log").string();
  // `exit` is written before `done` is notified and read after it.
  absl::Notification done;
  ChildExit exit;
  ASSIGN_OR_RETURN(const pid_t pid, children_->Start(spec, [&](ChildExit e) {
    exit = e;
    done.Notify();
  }));
  int last_sent = -1;
  for (;;) {
    if (done.WaitForNotificationWithTimeout(absl::Milliseconds(250))) break;
    if (context->IsCancelled()) {
      children_->Signal(pid, SIGKILL);
      done.WaitForNotification();
      return absl::CancelledError("the caller went away");
    }
    const nlohmann::json p =
        nlohmann::json::parse(ReadWholeFile((job.work / "progress.json").string()), nullptr,
                              /*allow_exceptions=*/false);
    if (p.is_discarded()) continue;
    const int now = p.value("episodes_done", 0);
    if (now == last_sent) continue;
    last_sent = now;
    v1::EvaluateProgress progress;
    progress.set_episodes_done(now);
    progress.set_episodes(job.episodes);
    writer->Write(progress);
  }
  if (!exit.ok()) {
    return absl::InvalidArgumentError(EvalError(job.work / "eval.log"));
  }
  const nlohmann::json j =
      nlohmann::json::parse(ReadWholeFile((job.work / "summary.json").string()), nullptr,
                            /*allow_exceptions=*/false);
  if (j.is_discarded()) return absl::InternalError("the evaluation wrote no summary");
  v1::EvaluateProgress last;
  last.set_episodes_done(job.episodes);
  last.set_episodes(job.episodes);
  RETURN_IF_ERROR(FillSummary(j, last.mutable_summary()));
  writer->Write(last);
  return absl::OkStatus();
}

grpc::Status LearnerServiceImpl::Evaluate(grpc::ServerContext* context,
                                          const v1::EvaluateRequest* request,
                                          grpc::ServerWriter<v1::EvaluateProgress>* writer) {
  return GuardedCall("Evaluate", options_.tokens, *context,
                     [&](const std::string& token) -> absl::Status {
                       EvaluationJob job;
                       const absl::Cleanup release = [&] {
                         if (job.run_id.empty()) return;
                         absl::MutexLock lock(&mu_);
                         if (--evaluating_[job.run_id] == 0) evaluating_.erase(job.run_id);
                       };
                       RETURN_IF_ERROR(PrepareEvaluation(request, OwnerOf(token), &job));
                       return RunEvaluation(job, context, writer);
                     });
}

grpc::Status LearnerServiceImpl::ExportPolicy(grpc::ServerContext* context,
                                              const v1::ExportPolicyRequest* request,
                                              v1::ExportPolicyResponse* reply) {
  return GuardedCall(
      "ExportPolicy", options_.tokens, *context, [&](const std::string& token) -> absl::Status {
        ASSIGN_OR_RETURN(RunRecord record, OwnedRun(request->run_id(), OwnerOf(token)));
        ASSIGN_OR_RETURN(const fs::path dir, NewestCheckpoint(*store_, record.run_id));
        const nlohmann::json state =
            nlohmann::json::parse(ReadWholeFile((dir / "state.json").string()), nullptr,
                                  /*allow_exceptions=*/false);
        std::string predictor;
        if (state.is_object()) predictor = state.value("predictor", "");
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
          if (!entry.is_regular_file() || !IsPolicyFile(entry.path(), predictor)) {
            continue;
          }
          v1::PolicyFile* f = reply->add_files();
          f->set_name(entry.path().filename().string());
          f->set_content(ReadWholeFile((entry.path()).string()));
          if (entry.path().extension() == ".pt") reply->set_needs_torch(true);
        }
        return absl::OkStatus();
      });
}

grpc::Status LearnerServiceImpl::UploadDemos(grpc::ServerContext* context,
                                             grpc::ServerReader<v1::UploadDemosChunk>* reader,
                                             v1::UploadDemosResponse* reply) {
  return GuardedCall(
      "UploadDemos", options_.tokens, *context, [&](const std::string&) -> absl::Status {
        v1::UploadDemosChunk chunk;
        if (!reader->Read(&chunk)) return absl::InvalidArgumentError("name: no chunk was sent");
        const std::string name = chunk.name();
        if (!IsDemoFileName(name)) {
          return absl::InvalidArgumentError(
              "name: a file name of [A-Za-z0-9._-], not starting with '.'");
        }
        const fs::path path = fs::path(store_->DemosDir()) / name;
        const fs::path tmp = path.string() + ".upload";
        std::ofstream out(tmp, std::ios::binary);
        if (!out) return absl::InternalError(absl::StrCat("cannot write ", tmp.string()));
        int64_t bytes = 0;
        do {
          if (!chunk.name().empty() && chunk.name() != name) {
            out.close();
            fs::remove(tmp);
            return absl::InvalidArgumentError("name: every chunk names the same file (or none)");
          }
          bytes += static_cast<int64_t>(chunk.data().size());
          if (bytes > options_.max_upload_bytes) {
            out.close();
            fs::remove(tmp);
            return absl::ResourceExhaustedError(
                absl::StrCat("data: over the server's --max-upload-mb (",
                             options_.max_upload_bytes >> 20, " MiB)"));
          }
          out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
        } while (reader->Read(&chunk));
        out.close();
        if (!out) {
          fs::remove(tmp);
          return absl::InternalError(absl::StrCat("cannot write ", tmp.string()));
        }
        std::error_code ec;
        fs::rename(tmp, path, ec);
        if (ec)
          return absl::InternalError(
              absl::StrCat("cannot write ", path.string(), ": ", ec.message()));
        reply->set_name(name);
        reply->set_bytes(bytes);
        return absl::OkStatus();
      });
}

grpc::Status LearnerServiceImpl::RecordDemos(grpc::ServerContext* context,
                                             const v1::RecordDemosRequest* request,
                                             v1::UploadDemosResponse* reply) {
  return GuardedCall(
      "RecordDemos", options_.tokens, *context, [&](const std::string&) -> absl::Status {
        const fs::path path = fs::path(store_->DemosDir()) / request->name();
        const std::string tmp = path.string() + ".recording";
        ASSIGN_OR_RETURN(const std::vector<std::string> args, DemosArgs(*request, tmp));
        RETURN_IF_ERROR(TakeJobSlot());
        const JobSlot slot(this);
        ChildSpec spec;
        spec.argv = {options_.auvhunt_binary};
        spec.argv.insert(spec.argv.end(), args.begin(), args.end());
        spec.log_file = tmp + ".log";
        auto exit = children_->RunToEnd(spec, options_.demos_timeout_s);
        std::error_code ec;
        if (!exit.ok() || !exit->ok()) {
          const std::string why = ErrorLine(spec.log_file);
          fs::remove(tmp, ec);
          fs::remove(spec.log_file, ec);
          if (!exit.ok()) return exit.status();
          return absl::InvalidArgumentError(AsFieldError(why.empty() ? "demos failed" : why));
        }
        fs::remove(spec.log_file, ec);
        fs::rename(tmp, path, ec);
        if (ec) return absl::InternalError(absl::StrCat("cannot write ", path.string()));
        reply->set_name(request->name());
        reply->set_bytes(static_cast<int64_t>(fs::file_size(path, ec)));
        return absl::OkStatus();
      });
}

grpc::Status LearnerServiceImpl::UploadCurriculum(grpc::ServerContext* context,
                                                  const v1::UploadCurriculumRequest* request,
                                                  v1::UploadCurriculumResponse* reply) {
  return GuardedCall(
      "UploadCurriculum", options_.tokens, *context, [&](const std::string&) -> absl::Status {
        const std::string& name = request->name();
        if (!IsDemoFileName(name) || name == "capture") {
          return absl::InvalidArgumentError(
              "name: a file name of [A-Za-z0-9._-], at most 128 characters, not starting with "
              "'.', other than \"capture\" (the default ladder's)");
        }
        if (request->ladder_json().size() > kMaxLadderBytes) {
          return absl::InvalidArgumentError(
              absl::StrCat("ladder_json: over ", kMaxLadderBytes, " bytes"));
        }
        auto ladder = learner::ParseCurriculum(request->ladder_json(), "ladder_json");
        if (!ladder.ok()) return absl::InvalidArgumentError(ladder.status().message());
        reply->set_name(name);
        reply->set_levels(static_cast<int>(ladder->levels.size()));
        // A stored ladder is never replaced: runs name it, and a resume
        // checks their ladder is the one they trained on.
        const fs::path path = fs::path(store_->CurriculaDir()) / name;
        std::error_code ec;
        if (fs::exists(path, ec)) {
          if (ReadWholeFile(path.string()) == request->ladder_json()) return absl::OkStatus();
          return absl::AlreadyExistsError(
              absl::StrCat("name: a different ladder \"", name,
                           "\" is stored (runs may name it); upload this one under another name"));
        }
        RETURN_IF_ERROR(WriteFileAtomically(path.string(), request->ladder_json()));
        reply->set_levels(static_cast<int>(ladder->levels.size()));
        return absl::OkStatus();
      });
}

}  // namespace auvhunt::server
