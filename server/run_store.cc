#include "server/run_store.h"

#include <openssl/sha.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/atomic_file.h"
#include "common/short_text.h"
#include "nlohmann/json.hpp"

namespace auvhunt::server {
namespace fs = std::filesystem;
namespace {

constexpr RunState kStates[] = {RunState::kRunning, RunState::kFinished, RunState::kStopped,
                                RunState::kFailed, RunState::kInterrupted};

nlohmann::json ToJson(const RunRecord& r) {
  return {{"run_id", r.run_id},
          {"state", RunStateName(r.state)},
          {"message", r.message},
          {"args", r.args},
          {"algorithm", r.algorithm},
          {"scenario", r.scenario},
          {"episodes_target", r.episodes_target},
          {"env_steps_target", r.env_steps_target},
          {"wall_cap_s", r.wall_cap_s},
          {"workers", r.workers},
          {"created_unix_s", r.created_unix_s},
          {"owner", r.owner}};
}

absl::StatusOr<RunRecord> FromJson(const nlohmann::json& j) {
  RunRecord r;
  try {
    r.run_id = j.at("run_id").get<std::string>();
    const std::string state = j.at("state").get<std::string>();
    bool known = false;
    for (RunState s : kStates) {
      if (state == RunStateName(s)) {
        r.state = s;
        known = true;
      }
    }
    if (!known) return absl::InvalidArgumentError(absl::StrCat("state: unknown \"", state, "\""));
    r.message = j.at("message").get<std::string>();
    r.args = j.at("args").get<std::vector<std::string>>();
    r.algorithm = j.at("algorithm").get<std::string>();
    r.scenario = j.at("scenario").get<std::string>();
    r.episodes_target = j.at("episodes_target").get<int>();
    r.env_steps_target = j.value("env_steps_target", int64_t{0});
    r.wall_cap_s = j.value("wall_cap_s", 0.0);
    r.workers = j.value("workers", 1);
    r.created_unix_s = j.at("created_unix_s").get<double>();
    r.owner = j.value("owner", std::string());
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(e.what());
  }
  return r;
}

// The number after "run-" in a run id, or 0.
int IdNumber(const std::string& id) {
  if (id.rfind("run-", 0) != 0) return 0;
  return std::atoi(id.c_str() + 4);
}

}  // namespace

const char* RunStateName(RunState state) {
  switch (state) {
    case RunState::kRunning:
      return "running";
    case RunState::kFinished:
      return "finished";
    case RunState::kStopped:
      return "stopped";
    case RunState::kFailed:
      return "failed";
    case RunState::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

RunTally ReadRunTally(const std::string& run_dir) {
  RunTally t;
  std::ifstream latest(fs::path(run_dir) / "latest");
  std::getline(latest, t.newest_checkpoint);
  if (!t.newest_checkpoint.empty()) {
    std::ifstream state(fs::path(run_dir) / "checkpoints" / t.newest_checkpoint / "state.json");
    const nlohmann::json j = nlohmann::json::parse(state, nullptr, /*allow_exceptions=*/false);
    if (j.is_object()) t.checkpoint_env_steps = j.value("env_steps", int64_t{0});
  }
  std::ifstream in(fs::path(run_dir) / "metrics.csv");
  std::string line;
  if (!std::getline(in, line)) return t;
  const std::vector<std::string> header = absl::StrSplit(line, ',');
  auto column = [&](const char* name) {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int outcome = column("outcome"), reward = column("reward_per_step"),
            steps = column("env_steps"), updates = column("updates"), wall = column("wall_s"),
            level = column("level");
  std::deque<std::vector<std::string>> recent;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    ++t.episodes;
    recent.push_back(absl::StrSplit(line, ','));
    if (recent.size() > 100) recent.pop_front();
  }
  if (recent.empty()) return t;
  auto number = [](const std::vector<std::string>& row, int k) {
    return k >= 0 && k < static_cast<int>(row.size()) ? std::atof(row[k].c_str()) : 0.0;
  };
  int captures = 0, level_captures = 0;
  double reward_sum = 0;
  for (const auto& row : recent) {
    const bool has_outcome = outcome >= 0 && outcome < static_cast<int>(row.size());
    captures += has_outcome && row[outcome] == "capture";
    level_captures += has_outcome && row[outcome] == "level_capture";
    reward_sum += number(row, reward);
    if (level >= 0) t.level = std::max(t.level, static_cast<int>(number(row, level)));
  }
  t.recent_level_success = static_cast<double>(level_captures) / recent.size();
  const auto& last = recent.back();
  const auto& first = recent.front();
  t.transitions = static_cast<int64_t>(number(last, steps));
  t.updates = static_cast<int64_t>(number(last, updates));
  t.recent_episodes = static_cast<int>(recent.size());
  t.recent_success = static_cast<double>(captures) / recent.size();
  t.recent_reward_per_step = reward_sum / recent.size();
  const double seconds = number(last, wall) - number(first, wall);
  if (seconds > 0 && recent.size() > 1) {
    t.updates_per_s = (number(last, updates) - number(first, updates)) / seconds;
    t.seconds_per_episode = seconds / (recent.size() - 1);
    const double env_steps = number(last, steps) - number(first, steps);
    if (env_steps > 0) t.seconds_per_env_step = seconds / env_steps;
  }
  return t;
}

absl::Status RunStore::Open() {
  std::error_code ec;
  for (const std::string& dir : {root_ + "/runs", DemosDir(), CurriculaDir()}) {
    fs::create_directories(dir, ec);
    if (ec) return absl::InternalError(absl::StrCat("--runs: ", dir, ": ", ec.message()));
  }
  // What a kill during Remove left behind (and the setup checks' folders
  // that earlier versions made).
  fs::remove_all(fs::path(root_) / "deleted", ec);
  fs::remove_all(fs::path(root_) / "checks", ec);
  ec.clear();
  absl::MutexLock lock(&mu_);
  for (const auto& entry : fs::directory_iterator(root_ + "/runs", ec)) {
    const std::string id = entry.path().filename().string();
    next_id_ = std::max(next_id_, IdNumber(id) + 1);
    std::ifstream in(entry.path() / "run.json");
    if (!in) continue;  // a folder made for a run that never started
    nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    auto record = FromJson(j);
    if (!record.ok()) {
      std::fprintf(stderr, "auvhunt-learner: %s/run.json skipped: %s\n", entry.path().c_str(),
                   std::string(record.status().message()).c_str());
      continue;
    }
    if (record->state == RunState::kRunning) {
      record->state = RunState::kInterrupted;
      record->message = "the learner service ended while it ran (ResumeRun continues it)";
      if (auto s = WriteFileAtomically((entry.path() / "run.json").string(),
                                       ToJson(*record).dump(2) + "\n");
          !s.ok()) {
        return s;
      }
    }
    runs_[record->run_id] = *record;
  }
  if (ec) return absl::InternalError(absl::StrCat("--runs: ", root_, "/runs: ", ec.message()));
  return absl::OkStatus();
}

std::string OwnerOf(const std::string& token) {
  if (token.empty()) return "";
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(token.data()), token.size(), digest);
  std::string owner = "sha256:";
  for (int i = 0; i < 16; ++i) absl::StrAppendFormat(&owner, "%02x", digest[i]);
  return owner;
}

absl::Status RunStore::Remove(const std::string& run_id) {
  absl::MutexLock lock(&mu_);
  auto it = runs_.find(run_id);
  if (it == runs_.end()) {
    return absl::NotFoundError(absl::StrCat("run_id: no run \"", ShortText(run_id), "\""));
  }
  if (it->second.state == RunState::kRunning) {
    return absl::FailedPreconditionError(
        absl::StrCat("run_id: ", ShortText(run_id), " is running (StopRun first)"));
  }
  const fs::path dir = RunDir(run_id);
  const fs::path gone = fs::path(root_) / "deleted" / run_id;
  const fs::path tombstone = fs::path(root_) / "runs" / (run_id + ".deleted");
  std::error_code ec;
  fs::create_directories(gone.parent_path(), ec);
  // The tombstone first (its id is never reused), then the move out of runs/.
  if (!ec) WriteFileAtomically(tombstone.string(), "").IgnoreError();
  if (!ec) fs::rename(dir, gone, ec);
  if (ec)
    return absl::InternalError(absl::StrCat("run_id: cannot remove ", run_id, ": ", ec.message()));
  runs_.erase(it);
  fs::remove_all(gone, ec);  // what is left, Open() removes
  return absl::OkStatus();
}

absl::StatusOr<std::string> RunStore::NewRunId() {
  absl::MutexLock lock(&mu_);
  for (;; ++next_id_) {
    const std::string id = absl::StrFormat("run-%06d", next_id_);
    std::error_code ec;
    if (fs::create_directory(fs::path(root_) / "runs" / id, ec)) {
      ++next_id_;
      return id;
    }
    if (ec)
      return absl::InternalError(absl::StrCat("--runs: cannot make ", id, ": ", ec.message()));
  }
}

absl::Status RunStore::Put(const RunRecord& record) {
  absl::MutexLock lock(&mu_);
  auto s = WriteFileAtomically(RunDir(record.run_id) + "/run.json", ToJson(record).dump(2) + "\n");
  if (!s.ok()) return s;
  runs_[record.run_id] = record;
  return absl::OkStatus();
}

absl::StatusOr<RunRecord> RunStore::Get(const std::string& run_id) const {
  absl::MutexLock lock(&mu_);
  auto it = runs_.find(run_id);
  if (it == runs_.end())
    return absl::NotFoundError(absl::StrCat("run_id: no run \"", ShortText(run_id), "\""));
  return it->second;
}

std::vector<RunRecord> RunStore::List() const {
  absl::MutexLock lock(&mu_);
  std::vector<RunRecord> out;
  for (const auto& [id, r] : runs_) out.push_back(r);
  return out;
}

std::string RunStore::RunDir(const std::string& run_id) const { return root_ + "/runs/" + run_id; }

}  // namespace auvhunt::server
