// The learner service end to end: real auvhunt-learner (and auvhunt-world)
// processes on loopback, real training and evaluation jobs.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "auvhunt/v1/learner.grpc.pb.h"
#include "server/job_requests.h"
#include "tests/server/server_process.h"
#include "tests/server/slab_layout.h"

namespace auvhunt {
namespace {
namespace fs = std::filesystem;
using testing::LearnerBinary;
using testing::ServerProcess;

std::string CliBinary() {
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  return std::string(dir != nullptr ? dir : "build/bin") + "/auvhunt";
}

// stdout of a shell command.
std::string Output(const std::string& command) {
  std::string out;
  std::FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

// The lines of `table` from "episodes" to "mean reward/step" (what every
// summary shares; `run` adds its wall time).
std::string SummaryLines(const std::string& table) {
  std::istringstream in(table);
  std::string line, out;
  bool on = false;
  while (std::getline(in, line)) {
    if (line.rfind("episodes ", 0) == 0) on = true;
    if (line.rfind("wall time", 0) == 0) on = false;
    if (on) out += line + "\n";
  }
  return out;
}

class LearnerServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    runs_ = fs::temp_directory_path() /
            ("auvhunt-learner-test-" + std::to_string(getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(runs_);
  }
  void TearDown() override {
    learner_.reset();
    fs::remove_all(runs_);
  }
  // Starts (or restarts) the service on the test's runs folder.
  void StartLearner(std::vector<std::string> flags = {}) {
    learner_.reset();
    flags.insert(flags.begin(), {"--runs", runs_.string()});
    learner_ = std::make_unique<ServerProcess>(LearnerBinary(), 0, flags);
    ASSERT_GT(learner_->port(), 0);
    auto channel = grpc::CreateChannel(learner_->address(), grpc::InsecureChannelCredentials());
    stub_ = v1::LearnerService::NewStub(channel);
    health_channel_ = channel;
  }
  // A short learn-chase run's request.
  static v1::StartRunRequest ShortRun(int episodes) {
    v1::StartRunRequest r;
    r.set_scenario("learn-chase");
    r.set_episodes(episodes);
    (*r.mutable_options())["hidden"] = "32";
    (*r.mutable_options())["eval-every"] = "0";
    return r;
  }
  grpc::Status Start(const v1::StartRunRequest& r, v1::Run* run) {
    grpc::ClientContext c;
    return stub_->StartRun(&c, r, run);
  }
  v1::Run Get(const std::string& id) {
    grpc::ClientContext c;
    v1::GetRunRequest r;
    r.set_run_id(id);
    v1::Run run;
    EXPECT_TRUE(stub_->GetRun(&c, r, &run).ok());
    return run;
  }
  // Watches a run to its end: the last state.
  v1::RunState WatchToEnd(const std::string& id, int* messages) {
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(5));
    v1::WatchRunRequest r;
    r.set_run_id(id);
    r.set_interval_s(0.2);
    auto reader = stub_->WatchRun(&c, r);
    v1::RunProgress p;
    v1::RunState last = v1::RUN_STATE_UNSPECIFIED;
    *messages = 0;
    while (reader->Read(&p)) {
      last = p.state();
      ++*messages;
    }
    EXPECT_TRUE(reader->Finish().ok());
    return last;
  }
  // Waits until the run has finished at least `episodes` episodes.
  void WaitForEpisodes(const std::string& id, int episodes) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
    while (Get(id).episodes() < episodes && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  bool Healthy() {
    auto health = grpc::CreateChannel(learner_->address(), grpc::InsecureChannelCredentials());
    return health->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(5));
  }

  fs::path runs_;
  std::unique_ptr<ServerProcess> learner_;
  std::unique_ptr<v1::LearnerService::Stub> stub_;
  std::shared_ptr<grpc::Channel> health_channel_;
};

TEST_F(LearnerServiceTest, ARunIsWatchedListedEvaluatedAndExportedLikeTheCli) {
  StartLearner();
  v1::Run run;
  ASSERT_TRUE(Start(ShortRun(6), &run).ok());
  EXPECT_EQ(run.state(), v1::RUN_STATE_RUNNING);
  EXPECT_EQ(run.episodes_target(), 6);
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_FINISHED);
  EXPECT_GE(messages, 1);
  {
    grpc::ClientContext c;
    v1::ListRunsResponse list;
    ASSERT_TRUE(stub_->ListRuns(&c, v1::ListRunsRequest(), &list).ok());
    ASSERT_EQ(list.runs_size(), 1);
    EXPECT_EQ(list.runs(0).run_id(), run.run_id());
    EXPECT_GE(list.runs(0).episodes(), 6);
    EXPECT_FALSE(list.runs(0).newest_checkpoint().empty());
  }
  // Evaluate equals `auvhunt eval` on the same checkpoint.
  grpc::ClientContext c;
  v1::EvaluateRequest er;
  er.set_run_id(run.run_id());
  er.set_scenario("learn-chase");
  er.set_episodes(20);
  auto reader = stub_->Evaluate(&c, er);
  v1::EvaluateProgress p, last;
  while (reader->Read(&p)) last = p;
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_TRUE(last.has_summary());
  EXPECT_EQ(last.summary().episodes(), 20);
  const fs::path run_dir = runs_ / "runs" / run.run_id();
  const std::string cli = Output(CliBinary() + " eval --checkpoint '" + run_dir.string() +
                                 "' --scenario learn-chase --episodes 20 2>/dev/null");
  EXPECT_EQ(SummaryLines(last.summary().table()), SummaryLines(cli));
  EXPECT_FALSE(SummaryLines(cli).empty());
  // The exported policy runs in `auvhunt run --policy learned`, the same episodes.
  grpc::ClientContext ec;
  v1::ExportPolicyRequest xr;
  xr.set_run_id(run.run_id());
  v1::ExportPolicyResponse exported;
  ASSERT_TRUE(stub_->ExportPolicy(&ec, xr, &exported).ok());
  EXPECT_FALSE(exported.needs_torch());
  const fs::path out = runs_ / "exported";
  fs::create_directories(out);
  for (const auto& f : exported.files()) {
    std::ofstream(out / f.name(), std::ios::binary) << f.content();
  }
  ASSERT_TRUE(fs::exists(out / "actors.json"));
  ASSERT_TRUE(fs::exists(out / "actors.bin"));
  const std::string ran =
      Output(CliBinary() + " run --policy learned --checkpoint '" + out.string() +
             "' --scenario learn-chase --episodes 20 --protocol frozen 2>/dev/null");
  EXPECT_EQ(SummaryLines(ran), SummaryLines(cli));
  EXPECT_TRUE(Healthy());
}

TEST_F(LearnerServiceTest, ARunStopsResumesAndSurvivesAKilledService) {
  StartLearner();
  v1::Run run;
  ASSERT_TRUE(Start(ShortRun(2000), &run).ok());
  WaitForEpisodes(run.run_id(), 3);
  {
    grpc::ClientContext c;
    v1::StopRunRequest r;
    r.set_run_id(run.run_id());
    v1::Run stopped;
    ASSERT_TRUE(stub_->StopRun(&c, r, &stopped).ok());
    EXPECT_EQ(stopped.state(), v1::RUN_STATE_STOPPED) << stopped.message();
    EXPECT_FALSE(stopped.newest_checkpoint().empty());  // it checkpointed on the way out
  }
  const int stopped_at = Get(run.run_id()).episodes();
  {
    grpc::ClientContext c;
    v1::ResumeRunRequest r;
    r.set_run_id(run.run_id());
    v1::Run resumed;
    ASSERT_TRUE(stub_->ResumeRun(&c, r, &resumed).ok());
    EXPECT_EQ(resumed.state(), v1::RUN_STATE_RUNNING);
  }
  WaitForEpisodes(run.run_id(), stopped_at + 2);
  EXPECT_GE(Get(run.run_id()).episodes(), stopped_at + 2);
  learner_->Kill();  // kill -9: its training process goes with it
  StartLearner();
  v1::Run after = Get(run.run_id());
  EXPECT_EQ(after.state(), v1::RUN_STATE_INTERRUPTED) << after.message();
  {
    grpc::ClientContext c;
    v1::ResumeRunRequest r;
    r.set_run_id(run.run_id());
    v1::Run resumed;
    ASSERT_TRUE(stub_->ResumeRun(&c, r, &resumed).ok());
    EXPECT_EQ(resumed.state(), v1::RUN_STATE_RUNNING);
  }
  const std::string log =
      Output("cat '" + (runs_ / "runs" / run.run_id() / "train.log").string() + "'");
  EXPECT_NE(log.find("stopped by a signal; resume with --resume"), std::string::npos) << log;
  grpc::ClientContext c;
  v1::StopRunRequest r;
  r.set_run_id(run.run_id());
  v1::Run stopped;
  ASSERT_TRUE(stub_->StopRun(&c, r, &stopped).ok());
  EXPECT_EQ(stopped.state(), v1::RUN_STATE_STOPPED);
}

TEST_F(LearnerServiceTest, BadRequestsGetClearCodesAndTheServiceStaysUp) {
  StartLearner({"--max-runs", "1"});
  struct Bad {
    const char* what;
    v1::StartRunRequest request;
    grpc::StatusCode code;
    std::string field;
  };
  std::vector<Bad> bad;
  bad.push_back(
      {"unknown algorithm", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT, "algorithm"});
  bad.back().request.set_algorithm("q-learning");
  bad.push_back({"bad layout", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT, "layout_json"});
  bad.back().request.clear_scenario();
  bad.back().request.set_layout_json("{\"volume\": 3}");
  bad.push_back({"unknown scenario", ShortRun(4), grpc::StatusCode::NOT_FOUND, "scenario"});
  bad.back().request.set_scenario("atlantis");
  bad.push_back({"a server path", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT, "scenario"});
  bad.back().request.set_scenario("/etc/hosts");
  bad.push_back(
      {"a bad option", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT, "options[critic]"});
  (*bad.back().request.mutable_options())["critic"] = "telepathy";
  bad.push_back(
      {"an unknown flag", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT, "options[warp]"});
  (*bad.back().request.mutable_options())["warp"] = "9";
  bad.push_back(
      {"the service's flag", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT, "options[out]"});
  (*bad.back().request.mutable_options())["out"] = "/tmp";
  bad.push_back({"a ladder file on the server", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT,
                 "options[curriculum]"});
  (*bad.back().request.mutable_options())["curriculum"] = "/etc/hosts";
  // The learner's numbers are checked in-process by the train flags'
  // library, named as options.
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{{"max-minutes", "-1"},
                                                        {"max-minutes", "nan"},
                                                        {"eval-episodes", "2000000000"},
                                                        {"hidden", "-1"},
                                                        {"envs", "-3"},
                                                        {"lr", "nan"},
                                                        {"loss", "1.5"},
                                                        {"extra-latency", "-2"},
                                                        {"warmup", "2000000000"},
                                                        {"eval-every", "2000000000"}}) {
    bad.push_back({"a number out of range", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT,
                   "options[" + flag + "]"});
    (*bad.back().request.mutable_options())[flag] = value;
  }
  bad.push_back({"an option value over 4096 characters", ShortRun(4),
                 grpc::StatusCode::INVALID_ARGUMENT, "options[critic]: over 4096 characters"});
  (*bad.back().request.mutable_options())["critic"] = std::string(5000, 'a');
  bad.push_back({"a megabyte of option name", ShortRun(4), grpc::StatusCode::INVALID_ARGUMENT,
                 "options[aaaa"});
  (*bad.back().request.mutable_options())[std::string(1 << 20, 'a')] = "1";
  bad.push_back({"demos not uploaded", ShortRun(4), grpc::StatusCode::NOT_FOUND, "demos"});
  bad.back().request.set_demos("none.demos");
  for (const Bad& b : bad) {
    v1::Run run;
    const grpc::Status s = Start(b.request, &run);
    EXPECT_EQ(s.error_code(), b.code) << b.what << ": " << s.error_message();
    EXPECT_EQ(s.error_message().rfind(b.field, 0), 0u) << b.what << ": " << s.error_message();
    EXPECT_LT(s.error_message().size(), 600u) << b.what << ": the request is not echoed whole";
  }
  {
    grpc::ClientContext c;
    v1::ListRunsResponse list;
    ASSERT_TRUE(stub_->ListRuns(&c, v1::ListRunsRequest(), &list).ok());
    EXPECT_EQ(list.runs_size(), 0);  // a refused request leaves nothing behind
  }
  {
    grpc::ClientContext c;
    v1::GetRunRequest r;
    r.set_run_id("run-424242");
    v1::Run run;
    const grpc::Status s = stub_->GetRun(&c, r, &run);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_EQ(s.error_message().rfind("run_id", 0), 0u) << s.error_message();
  }
  {
    grpc::ClientContext c;
    v1::GetRunRequest r;
    r.set_run_id(std::string(1 << 20, 'r'));
    v1::Run run;
    const grpc::Status s = stub_->GetRun(&c, r, &run);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_LT(s.error_message().size(), 200u) << "a megabyte of run id is cut short";
  }
  v1::Run first, second;
  ASSERT_TRUE(Start(ShortRun(2000), &first).ok());
  EXPECT_EQ(first.run_id(), "run-000001") << "the refused requests used up no run id";
  EXPECT_FALSE(fs::exists(runs_ / "checks" / "check-1")) << "a check's folder is removed";
  const grpc::Status s = Start(ShortRun(4), &second);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_NE(s.error_message().find("--max-runs"), std::string::npos) << s.error_message();
  {
    grpc::ClientContext c;
    v1::EvaluateRequest r;
    r.set_run_id(first.run_id());
    r.set_protocol("sideways");
    auto reader = stub_->Evaluate(&c, r);
    v1::EvaluateProgress p;
    while (reader->Read(&p)) {
    }
    const grpc::Status e = reader->Finish();
    EXPECT_EQ(e.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(e.error_message().rfind("protocol", 0), 0u) << e.error_message();
  }
  EXPECT_TRUE(Healthy());
  grpc::ClientContext c;
  v1::StopRunRequest r;
  r.set_run_id(first.run_id());
  v1::Run stopped;
  EXPECT_TRUE(stub_->StopRun(&c, r, &stopped).ok());
}

TEST_F(LearnerServiceTest, DemosRecordedOnTheServiceAreWhatARunClones) {
  StartLearner();
  grpc::ClientContext c;
  v1::RecordDemosRequest r;
  r.set_name("chase.demos");
  r.set_scenario("learn-chase");
  r.set_episodes(4);
  v1::UploadDemosResponse recorded;
  ASSERT_TRUE(stub_->RecordDemos(&c, r, &recorded).ok());
  EXPECT_GT(recorded.bytes(), 0);
  EXPECT_TRUE(fs::exists(runs_ / "demos" / "chase.demos"));
  v1::StartRunRequest run_request = ShortRun(4);
  run_request.set_demos("chase.demos");
  (*run_request.mutable_options())["pretrain-actor-steps"] = "10";
  v1::Run run;
  const grpc::Status started = Start(run_request, &run);
  ASSERT_TRUE(started.ok()) << started.error_message();
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_FINISHED);
  // The run's spec names the uploaded file.
  const std::string spec =
      Output("cat '" + (runs_ / "runs" / run.run_id() / "run_spec.json").string() + "'");
  EXPECT_NE(spec.find("chase.demos"), std::string::npos) << spec;
  // Demos of other episodes are refused by the field and the flag that differs.
  v1::StartRunRequest other = run_request;
  (*other.mutable_options())["evader-velocity"] = "";
  v1::Run refused;
  const grpc::Status mismatch = Start(other, &refused);
  EXPECT_EQ(mismatch.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(mismatch.error_message().rfind("demos: chase.demos: ", 0), 0u)
      << mismatch.error_message();
  EXPECT_NE(mismatch.error_message().find("--evader-velocity"), std::string::npos)
      << mismatch.error_message();
  EXPECT_EQ(mismatch.error_message().find(runs_.string()), std::string::npos)
      << "no server path: " << mismatch.error_message();
  // A bad name or policy is refused before anything runs.
  grpc::ClientContext bad_context;
  r.set_name("../escape");
  const grpc::Status bad = stub_->RecordDemos(&bad_context, r, &recorded);
  EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(bad.error_message().rfind("name", 0), 0u) << bad.error_message();
  grpc::ClientContext policy_context;
  r.set_name("x.demos");
  r.set_policy("telepathic");
  const grpc::Status policy = stub_->RecordDemos(&policy_context, r, &recorded);
  EXPECT_EQ(policy.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(policy.error_message().find("policy"), std::string::npos) << policy.error_message();
  EXPECT_FALSE(fs::exists(runs_ / "demos" / "x.demos"));
}

// Every flag of `auvhunt train` is either taken through options or refused,
// by one list each (server/job_requests.cc): a flag added to train is refused
// by the service until it is entered in one, and this test fails until then.
// 4096 slabs over a 10 km footprint: the run's setup check and its training
// build the world within the box grid's budget (~10 GB unbounded).
TEST_F(LearnerServiceTest, AFullVolumeLayoutOfFourThousandBoxesTrainsWithinItsBudget) {
  StartLearner();
  v1::StartRunRequest r = ShortRun(1);
  r.clear_scenario();
  r.set_layout_json(testing::FullFootprintSlabsJson());
  v1::Run run;
  const grpc::Status started = Start(r, &run);
  ASSERT_TRUE(started.ok()) << started.error_message();
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_FINISHED)
      << Get(run.run_id()).message();
  EXPECT_EQ(Get(run.run_id()).episodes(), 1);
  // train.log states what the world's geometry counts: the grid within its
  // 64 MiB budget (FCL objects, tree and boxes beside it).
  const std::string log =
      Output("cat '" + (runs_ / "runs" / run.run_id() / "train.log").string() + "'");
  const size_t at = log.find("geometry: ");
  ASSERT_NE(at, std::string::npos) << log;
  const double counted_mb = std::stod(log.substr(at + 10));
  EXPECT_GT(counted_mb, 1.0) << log.substr(at, 120);
  EXPECT_LT(counted_mb, (64 + 16) * 1.048576) << log.substr(at, 120);
  EXPECT_NE(log.find("box grid: ", at), std::string::npos) << log.substr(at, 120);
}

// A run given as a run spec (what `train --print-run-spec` prints) is
// checked by the service itself, with no setup check in a child process,
// and trained by `train --run-spec`; a bad one is refused naming the spec's
// dotted field, leaving nothing behind.
TEST_F(LearnerServiceTest, ARunFromARunSpecIsCheckedInProcessAndTrained) {
  StartLearner();
  const std::string printed =
      Output(CliBinary() +
             " train --print-run-spec --scenario learn-chase --episodes 2 --hidden 32 "
             "--eval-every 0 2>&1");
  ASSERT_NE(printed.find("auvhunt.run_spec.v1"), std::string::npos) << printed;
  struct Bad {
    std::string json;
    grpc::StatusCode code;
    std::string message;
  };
  const std::vector<Bad> bad = {
      {R"({"learner": {"sac": {"hidden": -1}}})", grpc::StatusCode::INVALID_ARGUMENT,
       "run_spec_json.learner.sac.hidden: "},
      {R"({"learner": {"mappo": {}}})", grpc::StatusCode::INVALID_ARGUMENT,
       "run_spec_json.learner.mappo: not read by sac"},
      {R"({"stack": {"guide": "scripted", "dagger_expert": "scripted-v2"}})",
       grpc::StatusCode::INVALID_ARGUMENT, "run_spec_json.stack.dagger_expert: not with"},
      {R"({"scenario": "/etc/hosts"})", grpc::StatusCode::INVALID_ARGUMENT,
       "run_spec_json.scenario: "},
      {R"({"scenario": "atlantis"})", grpc::StatusCode::NOT_FOUND, "run_spec_json.scenario: "},
      {R"({"stack": {"demos": "none.demos"}})", grpc::StatusCode::NOT_FOUND,
       "run_spec_json.stack.demos: no demo file"},
      {"{", grpc::StatusCode::INVALID_ARGUMENT, "run_spec_json: not JSON"},
  };
  for (const Bad& b : bad) {
    v1::StartRunRequest r;
    r.set_run_spec_json(b.json);
    v1::Run run;
    const grpc::Status s = Start(r, &run);
    EXPECT_EQ(s.error_code(), b.code) << b.json << ": " << s.error_message();
    EXPECT_EQ(s.error_message().rfind(b.message, 0), 0u) << b.json << ": " << s.error_message();
  }
  {
    v1::StartRunRequest r = ShortRun(2);
    r.set_run_spec_json(printed);
    v1::Run run;
    const grpc::Status s = Start(r, &run);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(s.error_message().rfind("scenario: not with run_spec_json", 0), 0u)
        << s.error_message();
  }
  // No setup check ran in a child process, and no run was made.
  EXPECT_TRUE(!fs::exists(runs_ / "checks") || fs::is_empty(runs_ / "checks"));
  EXPECT_TRUE(!fs::exists(runs_ / "runs") || fs::is_empty(runs_ / "runs"));
  v1::StartRunRequest r;
  r.set_run_spec_json(printed);
  v1::Run run;
  const grpc::Status started = Start(r, &run);
  ASSERT_TRUE(started.ok()) << started.error_message();
  EXPECT_EQ(run.algorithm(), "sac");
  EXPECT_EQ(run.scenario(), "learn-chase");
  EXPECT_EQ(run.episodes_target(), 2);
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_FINISHED)
      << Get(run.run_id()).message();
  EXPECT_EQ(Get(run.run_id()).episodes(), 2);
  EXPECT_TRUE(fs::exists(runs_ / "runs" / run.run_id() / "run_spec.json"));
}

// DeleteRun removes a run that is not running, record and folder, and its
// id is not handed out again (also after a restart of the service).
TEST_F(LearnerServiceTest, ADeletedRunIsGoneAndItsIdIsNeverReused) {
  StartLearner();
  v1::Run run;
  ASSERT_TRUE(Start(ShortRun(100000), &run).ok());
  auto remove = [&](const std::string& id) {
    grpc::ClientContext c;
    v1::DeleteRunRequest r;
    r.set_run_id(id);
    v1::DeleteRunResponse out;
    return stub_->DeleteRun(&c, r, &out);
  };
  const grpc::Status running = remove(run.run_id());
  EXPECT_EQ(running.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(running.error_message().find("StopRun"), std::string::npos) << running.error_message();
  // The command line says it in its own words.
  const std::string cli = Output(CliBinary() + " jobs delete " + run.run_id() + " --learner " +
                                 learner_->address() + " 2>&1");
  EXPECT_NE(cli.find("is running (`auvhunt jobs stop` first)"), std::string::npos) << cli;
  EXPECT_EQ(cli.find("StopRun"), std::string::npos) << cli;
  WaitForEpisodes(run.run_id(), 1);
  {
    grpc::ClientContext c;
    v1::StopRunRequest r;
    r.set_run_id(run.run_id());
    v1::Run stopped;
    ASSERT_TRUE(stub_->StopRun(&c, r, &stopped).ok());
  }
  const fs::path dir = runs_ / "runs" / run.run_id();
  ASSERT_TRUE(fs::exists(dir / "metrics.csv"));
  {
    // While an Evaluate reads the run, it is not deleted.
    grpc::ClientContext c;
    v1::EvaluateRequest er;
    er.set_run_id(run.run_id());
    er.set_scenario("learn-chase");
    er.set_episodes(100000);
    auto reader = stub_->Evaluate(&c, er);
    v1::EvaluateProgress p;
    ASSERT_TRUE(reader->Read(&p)) << "the evaluation streams its progress";
    const grpc::Status evaluated = remove(run.run_id());
    EXPECT_EQ(evaluated.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_NE(evaluated.error_message().find("is being evaluated"), std::string::npos)
        << evaluated.error_message();
    c.TryCancel();
    while (reader->Read(&p)) {
    }
    reader->Finish();
  }
  // The cancelled Evaluate lets go of the run once its handler has ended.
  grpc::Status removed;
  for (int k = 0; k < 100; ++k) {
    removed = remove(run.run_id());
    if (removed.error_code() != grpc::StatusCode::FAILED_PRECONDITION) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(removed.ok()) << removed.error_message();
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(remove(run.run_id()).error_code(), grpc::StatusCode::NOT_FOUND);
  {
    grpc::ClientContext c;
    v1::GetRunRequest r;
    r.set_run_id(run.run_id());
    v1::Run gone;
    EXPECT_EQ(stub_->GetRun(&c, r, &gone).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  StartLearner();  // a new process reads the store again
  // Started from the command line and watched through a pipe: the run's
  // line first, then its progress.
  const std::string started = Output(
      CliBinary() + " jobs start --watch --interval 0.2 --scenario learn-chase --episodes 1 " +
      "--hidden 32 --eval-every 0 --learner " + learner_->address() + " 2>&1");
  ASSERT_EQ(started.rfind("run-", 0), 0u) << started;
  EXPECT_NE(started.find("finished"), std::string::npos) << started;
  v1::Run next;
  next.set_run_id(started.substr(0, started.find(' ')));
  EXPECT_NE(next.run_id(), run.run_id());
  EXPECT_GT(next.run_id(), run.run_id());
  grpc::ClientContext c;
  v1::ListRunsResponse list;
  ASSERT_TRUE(stub_->ListRuns(&c, v1::ListRunsRequest(), &list).ok());
  ASSERT_EQ(list.runs_size(), 1);
  EXPECT_EQ(list.runs(0).run_id(), next.run_id());
}

// With tokens, a run belongs to the token that started it: another token
// neither sees nor stops it, and each token has its own share of the runs.
TEST_F(LearnerServiceTest, EachTokenSeesItsOwnRunsAndHasItsOwnQuota) {
  const fs::path tokens = runs_.string() + "-tokens";
  std::ofstream(tokens) << "alpha-token\nbeta-token\n";
  StartLearner({"--auth-token-file", tokens.string(), "--max-runs", "3"});
  auto as = [](const char* token, grpc::ClientContext* c) {
    c->AddMetadata("authorization", std::string("Bearer ") + token);
  };
  auto start = [&](const char* token, v1::Run* run) {
    grpc::ClientContext c;
    as(token, &c);
    return stub_->StartRun(&c, ShortRun(100000), run);
  };
  v1::Run a1, a2, b1;
  ASSERT_TRUE(start("alpha-token", &a1).ok());
  const grpc::Status second = start("alpha-token", &a2);
  EXPECT_EQ(second.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << second.error_message();
  EXPECT_NE(second.error_message().find("--max-runs-per-token is 1"), std::string::npos)
      << second.error_message();
  ASSERT_TRUE(start("beta-token", &b1).ok());  // beta's share is its own
  {
    grpc::ClientContext c;
    as("beta-token", &c);
    v1::GetRunRequest r;
    r.set_run_id(a1.run_id());
    v1::Run seen;
    EXPECT_EQ(stub_->GetRun(&c, r, &seen).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext c;
    as("beta-token", &c);
    v1::StopRunRequest r;
    r.set_run_id(a1.run_id());
    v1::Run stopped;
    EXPECT_EQ(stub_->StopRun(&c, r, &stopped).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  for (const char* token : {"alpha-token", "beta-token"}) {
    grpc::ClientContext c;
    as(token, &c);
    v1::ListRunsResponse list;
    ASSERT_TRUE(stub_->ListRuns(&c, v1::ListRunsRequest(), &list).ok());
    ASSERT_EQ(list.runs_size(), 1) << token;
    EXPECT_EQ(list.runs(0).run_id(), token[0] == 'a' ? a1.run_id() : b1.run_id());
  }
  // The token itself is never written, only its digest.
  std::ifstream record(runs_ / "runs" / a1.run_id() / "run.json");
  std::stringstream text;
  text << record.rdbuf();
  EXPECT_EQ(text.str().find("alpha-token"), std::string::npos);
  EXPECT_NE(text.str().find("\"owner\": \"sha256:"), std::string::npos) << text.str();
  for (const auto& [token, id] :
       {std::pair{"alpha-token", a1.run_id()}, {"beta-token", b1.run_id()}}) {
    grpc::ClientContext c;
    as(token, &c);
    v1::StopRunRequest r;
    r.set_run_id(id);
    v1::Run stopped;
    EXPECT_TRUE(stub_->StopRun(&c, r, &stopped).ok());
  }
  fs::remove(tokens);
}

// A run's ETA is what is left of the budget at its rate, cut to what is left
// of the session's cap (a run stopped by --max-minutes at 2 min shows no ETA
// past it).
TEST(LearnerServiceEtaTest, TheEtaIsTheBudgetsRestCutToTheSessionsCap) {
  EXPECT_DOUBLE_EQ(server::RunEtaSeconds(239, 0, 0), 239);    // no cap
  EXPECT_DOUBLE_EQ(server::RunEtaSeconds(239, 30, 120), 90);  // the cap comes first
  EXPECT_DOUBLE_EQ(server::RunEtaSeconds(50, 30, 120), 50);   // the budget comes first
  EXPECT_DOUBLE_EQ(server::RunEtaSeconds(239, 130, 120), 0);  // past the cap
}

TEST(LearnerServiceFlagsTest, EveryTrainFlagIsTakenOrRefusedByName) {
  std::istringstream help(Output(CliBinary() + " train --help 2>&1"));
  const std::vector<std::string> taken = server::TakenTrainOptions();
  const std::vector<std::string> refused = server::RefusedTrainOptions();
  auto in = [](const std::vector<std::string>& list, const std::string& name) {
    return std::find(list.begin(), list.end(), name) != list.end();
  };
  int flags = 0;
  for (std::string line; std::getline(help, line);) {
    const size_t at = line.find("--");
    if (at == std::string::npos || line.find_first_not_of(" -,hq", 0) < at) continue;
    size_t end = at + 2;
    while (end < line.size() &&
           (std::isalnum(static_cast<unsigned char>(line[end])) || line[end] == '-')) {
      ++end;
    }
    const std::string name = line.substr(at + 2, end - at - 2);
    ++flags;
    EXPECT_TRUE(in(taken, name) != in(refused, name))
        << "--" << name << ": enter it in kTakenOptions or kRefusedOptions (exactly one)";
  }
  EXPECT_GT(flags, 50);
  for (const std::string& name : taken) EXPECT_FALSE(in(refused, name)) << name;
}

// A ladder uploaded once is named by runs; a bad one is refused naming its
// field, and the run's progress carries its level.
TEST_F(LearnerServiceTest, UploadedLaddersAreNamedByRunsAndTheLevelIsWatched) {
  StartLearner();
  auto upload = [&](const std::string& name, const std::string& json,
                    v1::UploadCurriculumResponse* reply) {
    grpc::ClientContext c;
    v1::UploadCurriculumRequest r;
    r.set_name(name);
    r.set_ladder_json(json);
    return stub_->UploadCurriculum(&c, r, reply);
  };
  v1::UploadCurriculumResponse reply;
  const grpc::Status bad =
      upload("bad.json", R"({"levels": [{"start_scale": 0.3}, {"start_scale": 7}]})", &reply);
  EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bad.error_message().find("ladder_json"), std::string::npos) << bad.error_message();
  EXPECT_NE(bad.error_message().find("levels[1].start_scale"), std::string::npos)
      << bad.error_message();
  EXPECT_FALSE(fs::exists(runs_ / "curricula" / "bad.json"));
  EXPECT_EQ(upload("../up.json", "{}", &reply).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(upload("big.json", std::string(70000, ' '), &reply).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  // A first level any team meets at once, then the scenario's rule.
  const std::string easy =
      R"({"levels": [{"capture_radius_m": 10000, "max_gap_deg": "none"}, {}],
          "window": 2, "promote_at": 1, "replay": 0})";
  const grpc::Status good = upload("easy.json", easy, &reply);
  ASSERT_TRUE(good.ok()) << good.error_message();
  EXPECT_EQ(reply.levels(), 2);
  // The same ladder again is taken; another under that name is not.
  EXPECT_TRUE(upload("easy.json", easy, &reply).ok());
  EXPECT_EQ(upload("easy.json", R"({"levels": [{}]})", &reply).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  v1::StartRunRequest request = ShortRun(8);
  (*request.mutable_options())["envs"] = "2";
  (*request.mutable_options())["curriculum"] = "missing.json";
  v1::Run run;
  EXPECT_EQ(Start(request, &run).error_code(), grpc::StatusCode::NOT_FOUND);
  (*request.mutable_options())["curriculum"] = "easy.json";
  const grpc::Status started = Start(request, &run);
  ASSERT_TRUE(started.ok()) << started.error_message();
  grpc::ClientContext c;
  c.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(5));
  v1::WatchRunRequest w;
  w.set_run_id(run.run_id());
  w.set_interval_s(0.2);
  auto reader = stub_->WatchRun(&c, w);
  v1::RunProgress p, last;
  int highest = -1;
  while (reader->Read(&p)) {
    highest = std::max(highest, p.level());
    last = p;
  }
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(last.state(), v1::RUN_STATE_FINISHED) << last.message();
  EXPECT_EQ(highest, 1);  // promoted to the scenario's rule
  EXPECT_GT(last.recent_level_success(), 0.0);
  std::ifstream metrics(runs_ / "runs" / run.run_id() / "metrics.csv");
  std::string header;
  std::getline(metrics, header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "level");
  // The run's checkpoints name the ladder, not the service's folder for it.
  std::ifstream latest(runs_ / "runs" / run.run_id() / "latest");
  std::string checkpoint;
  std::getline(latest, checkpoint);
  std::ifstream state(runs_ / "runs" / run.run_id() / "checkpoints" / checkpoint / "state.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(text.find("\"easy.json\""), std::string::npos);
  EXPECT_EQ(text.find("curricula/"), std::string::npos);
}

// A MAPPO run's budget is in env-steps: the run records it, and finishes
// when its transitions reach it (not at an episode count it never had).
TEST_F(LearnerServiceTest, AMappoRunsBudgetIsItsEnvSteps) {
  StartLearner();
  v1::StartRunRequest r;
  r.set_algorithm("mappo");
  r.set_scenario("learn-chase");
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{{"env-steps", "1600"},
                                                        {"envs", "4"},
                                                        {"rollout-steps", "50"},
                                                        {"hidden", "16"},
                                                        {"eval-every-steps", "0"}}) {
    (*r.mutable_options())[flag] = value;
  }
  v1::Run run;
  const grpc::Status started = Start(r, &run);
  ASSERT_TRUE(started.ok()) << started.error_message();
  EXPECT_EQ(run.env_steps_target(), 1600);
  EXPECT_EQ(run.episodes_target(), 0);
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_FINISHED);
  const v1::Run done = Get(run.run_id());
  EXPECT_EQ(done.state(), v1::RUN_STATE_FINISHED) << done.message();
  EXPECT_GT(done.episodes(), 0);
}

TEST_F(LearnerServiceTest, ARunStepsItsEpisodesOnWorldServers) {
  ServerProcess world_a, world_b;
  ASSERT_GT(world_a.port(), 0);
  ASSERT_GT(world_b.port(), 0);
  StartLearner({"--world", world_a.address() + "," + world_b.address()});
  v1::Run run;
  ASSERT_TRUE(Start(ShortRun(6), &run).ok());
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_FINISHED)
      << Get(run.run_id()).message();
  bool remote = false;
  const v1::Run finished = Get(run.run_id());
  for (const auto& a : finished.args()) remote |= a == "--server";
  EXPECT_TRUE(remote);
  // A world server gone: the run's setup check says so, the service stays up.
  world_a.Kill();
  world_b.Kill();
  v1::Run refused;
  const grpc::Status s = Start(ShortRun(6), &refused);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
  EXPECT_TRUE(Healthy());
}

}  // namespace
}  // namespace auvhunt

namespace auvhunt {
namespace {

// A MAPPO run on two data-parallel ranks (`workers: 2`, docs/distributed.md):
// it takes two of --max-runs, its ranks write one run, StopRun stops both,
// and what cannot run is refused by field.
TEST_F(LearnerServiceTest, AMappoRunOnTwoWorkersTakesTwoSlotsAndStopsAsOne) {
  StartLearner({"--max-runs", "2"});
  v1::StartRunRequest r;
  r.set_algorithm("mappo");
  r.set_scenario("learn-chase");
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{{"env-steps", "50000000"},
                                                        {"envs", "4"},
                                                        {"rollout-steps", "16"},
                                                        {"hidden", "16"},
                                                        {"eval-every-steps", "0"}}) {
    (*r.mutable_options())[flag] = value;
  }
  struct Bad {
    std::function<void(v1::StartRunRequest*)> change;
    grpc::StatusCode code;
    std::string expect;
  } bad[] = {
      {[](v1::StartRunRequest* b) { b->set_workers(3); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
       "workers: 3 ranks need as many cores"},
      {[](v1::StartRunRequest* b) { b->set_workers(65); }, grpc::StatusCode::INVALID_ARGUMENT,
       "workers: must be in [0, 64]"},
      {[](v1::StartRunRequest* b) {
         b->set_workers(2);
         b->set_algorithm("sac");
         b->clear_options();
       },
       grpc::StatusCode::INVALID_ARGUMENT,
       "workers: data-parallel training is for algorithm mappo"},
      {[](v1::StartRunRequest* b) { (*b->mutable_options())["workers"] = "2"; },
       grpc::StatusCode::INVALID_ARGUMENT, "workers"},
      {[](v1::StartRunRequest* b) { (*b->mutable_options())["rendezvous"] = "10.0.0.1:5"; },
       grpc::StatusCode::INVALID_ARGUMENT, "rendezvous"},
  };
  for (const Bad& b : bad) {
    v1::StartRunRequest request = r;
    b.change(&request);
    v1::Run refused;
    const grpc::Status s = Start(request, &refused);
    EXPECT_EQ(s.error_code(), b.code) << s.error_message();
    EXPECT_NE(s.error_message().find(b.expect), std::string::npos) << s.error_message();
  }
  r.set_workers(2);
  v1::Run run;
  const grpc::Status started = Start(r, &run);
  ASSERT_TRUE(started.ok()) << started.error_message();
  EXPECT_NE(std::find(run.args().begin(), run.args().end(), "--workers"), run.args().end());
  // Its two ranks hold both slots.
  v1::Run another;
  EXPECT_EQ(Start(ShortRun(2), &another).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const fs::path dir = runs_ / "runs" / run.run_id();
  WaitForEpisodes(run.run_id(), 20);
  EXPECT_TRUE(fs::exists(dir / "ranks" / "1.log")) << Output("cat " + (dir / "train.log").string());
  {
    grpc::ClientContext c;
    v1::StopRunRequest stop;
    stop.set_run_id(run.run_id());
    v1::Run stopped;
    ASSERT_TRUE(stub_->StopRun(&c, stop, &stopped).ok());
  }
  int messages = 0;
  EXPECT_EQ(WatchToEnd(run.run_id(), &messages), v1::RUN_STATE_STOPPED);
  // Both ranks wrote episodes into rank 0's metrics, and stopped with it.
  std::ifstream metrics(dir / "metrics.csv");
  std::string header, line;
  std::getline(metrics, header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "rank");
  std::set<std::string> ranks;
  while (std::getline(metrics, line)) ranks.insert(line.substr(line.rfind(',') + 1));
  EXPECT_EQ(ranks, (std::set<std::string>{"0", "1"}));
  // No rank outlives the run ("[r]" keeps pgrep's own shell out).
  EXPECT_EQ(Output("pgrep -f '" + dir.parent_path().string() + "/[" + run.run_id().substr(0, 1) +
                   "]" + run.run_id().substr(1) + "/run_spec.json' | wc -l"),
            "0\n");
  // The slots are free again.
  EXPECT_TRUE(Start(ShortRun(2), &another).ok());
}

}  // namespace
}  // namespace auvhunt
