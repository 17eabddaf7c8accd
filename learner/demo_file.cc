#include "learner/demo_file.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "common/atomic_file.h"
#include "common/file_guard.h"
#include "common/status_macros.h"
#include "nlohmann/json.hpp"
#include "sim/env_spec_json.h"

namespace auvhunt::learner {
namespace {

// A demo file is read only when it is a regular file of at most this size
// (200 episodes on `training` take 39 MB).
constexpr uint64_t kMaxDemoFileBytes = 8ull << 30;

struct Shape {
  int h, d, g, links;
  explicit Shape(const sim::EnvSpec& spec)
      : h(spec.num_hunters),
        d(spec.observation_size()),
        g(spec.global_state_size()),
        links(spec.num_hunters * (spec.num_hunters - 1)) {}
};

// Appends the rows of env k of `step` (its `final_` arrays when `final`).
void AppendState(const sim::BatchStep& step, int k, bool final, const Shape& s, DemoEpisode* e) {
  const auto& obs = final ? step.final_observation : step.observation;
  const auto& global = final ? step.final_global_state : step.global_state;
  const auto& ages = final ? step.final_information_age : step.information_age;
  const size_t hd = static_cast<size_t>(s.h) * s.d;
  e->observation.insert(e->observation.end(), obs.begin() + k * hd, obs.begin() + (k + 1) * hd);
  e->global_state.insert(e->global_state.end(), global.begin() + k * s.g,
                         global.begin() + (k + 1) * s.g);
  e->information_age.insert(e->information_age.end(), ages.begin() + k * s.links,
                            ages.begin() + (k + 1) * s.links);
}

template <typename T>
void WriteArray(std::ostream& out, const std::vector<T>& v) {
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(T)));
}

template <typename T>
bool ReadArray(std::istream& in, size_t n, std::vector<T>* v) {
  v->resize(n);
  in.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(T)));
  return static_cast<bool>(in);
}

nlohmann::json HeaderToJson(const DemoSet& demos) {
  const DemoHeader& h = demos.header;
  return {{"format", kDemosFormat},
          {"policy", h.policy},
          {"scenario", h.scenario},
          {"first_seed", h.first_seed},
          {"predictor_from", h.predictor_from},
          {"command", h.command},
          {"episodes", demos.episodes.size()},
          {"rows", demos.rows()},
          {"successes", demos.successes()},
          {"env_spec", nlohmann::json::parse(sim::SpecToJson(h.spec))}};
}

}  // namespace

int64_t DemoSet::rows() const {
  int64_t n = 0;
  for (const auto& e : episodes) n += e.steps(header.spec.num_hunters);
  return n;
}

int DemoSet::successes() const {
  return static_cast<int>(std::count_if(episodes.begin(), episodes.end(), [](const auto& e) {
    return e.outcome == sim::Outcome::kCapture;
  }));
}

absl::StatusOr<std::vector<DemoEpisode>> RecordDemos(sim::BatchedEnv* env, sim::Policy* policy,
                                                     int count) {
  if (count < 1) return absl::InvalidArgumentError("episodes: must be >= 1");
  const Shape s(env->spec());
  const int n = env->num_envs();
  sim::BatchStep step, next;
  RETURN_IF_ERROR(env->Reset(&step));
  if (step.global_state.size() < static_cast<size_t>(n) * s.g ||
      step.information_age.size() < static_cast<size_t>(n) * s.links) {
    return absl::FailedPreconditionError(
        "demos: the environment must report the global state and the information ages");
  }
  std::vector<DemoEpisode> running(n);
  for (int k = 0; k < n; ++k) {
    running[k].number = step.episode[k];
    AppendState(step, k, false, s, &running[k]);
  }
  std::map<int64_t, DemoEpisode> done;
  std::vector<float> actions;
  const size_t per_env = static_cast<size_t>(s.h) * 3;
  while (static_cast<int>(done.size()) < count) {
    policy->Act(step, &actions);
    RETURN_IF_ERROR(env->Step(actions, &next));
    for (int k = 0; k < n; ++k) {
      DemoEpisode& e = running[k];
      for (size_t a = 0; a < per_env; ++a) {
        e.action.push_back(
            std::clamp(actions[k * per_env + a], -kDemoActionLimit, kDemoActionLimit));
      }
      e.reward.insert(e.reward.end(), next.reward.begin() + k * s.h,
                      next.reward.begin() + (k + 1) * s.h);
      const bool ended = next.terminated[k] || next.truncated[k];
      AppendState(next, k, ended, s, &e);
      if (!ended) continue;
      e.terminated = next.terminated[k];
      e.truncated = next.truncated[k];
      e.outcome = next.outcome[k];
      if (e.number < count) done.emplace(e.number, std::move(e));
      running[k] = DemoEpisode{};
      running[k].number = next.episode[k];
      AppendState(next, k, false, s, &running[k]);
    }
    std::swap(step, next);
  }
  std::vector<DemoEpisode> out;
  for (auto& [number, e] : done) out.push_back(std::move(e));
  return out;
}

absl::Status WriteDemos(const std::string& path, const DemoSet& demos) {
  std::ostringstream out(std::ios::binary);
  const std::string header = HeaderToJson(demos).dump();
  out << kDemosFormat << "\n" << header << "\n";
  for (const auto& e : demos.episodes) {
    const int64_t fields[5] = {e.number, e.steps(demos.header.spec.num_hunters), e.terminated,
                               e.truncated, static_cast<int64_t>(e.outcome)};
    out.write(reinterpret_cast<const char*>(fields), sizeof fields);
    WriteArray(out, e.observation);
    WriteArray(out, e.global_state);
    WriteArray(out, e.information_age);
    WriteArray(out, e.action);
    WriteArray(out, e.reward);
  }
  return WriteFileAtomically(path, out.str());
}

absl::StatusOr<DemoSet> ReadDemos(const std::string& path) {
  RETURN_IF_ERROR(CheckRegularFile(path, kMaxDemoFileBytes, "demo file"));
  std::error_code size_error;
  const uint64_t file_bytes = std::filesystem::file_size(path, size_error);
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot read the demo file"));
  std::string format, header_line;
  std::getline(in, format);
  if (format != kDemosFormat) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a demo file (expected a first line '", kDemosFormat, "')"));
  }
  std::getline(in, header_line);
  DemoSet demos;
  int64_t episodes = 0, rows = 0;
  try {
    const nlohmann::json j = nlohmann::json::parse(header_line);
    DemoHeader& h = demos.header;
    h.policy = j.at("policy").get<std::string>();
    h.scenario = j.at("scenario").get<std::string>();
    h.first_seed = j.at("first_seed").get<uint64_t>();
    h.predictor_from = j.value("predictor_from", "");
    h.command = j.value("command", "");
    episodes = j.at("episodes").get<int64_t>();
    rows = j.at("rows").get<int64_t>();
    ASSIGN_OR_RETURN(h.spec, sim::SpecFromJson(j.at("env_spec").dump()));
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": corrupt header: ", e.what()));
  }
  const Shape s(demos.header.spec);
  if (episodes < 0 || episodes > 1000000) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": corrupt header: episodes ", episodes));
  }
  for (int64_t i = 0; i < episodes; ++i) {
    int64_t fields[5];
    in.read(reinterpret_cast<char*>(fields), sizeof fields);
    const int64_t t = fields[1];
    if (!in || t < 1 || t > 1000000 || fields[4] < 0 || fields[4] > 16) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": truncated or corrupt at episode ", i, " of ", episodes));
    }
    DemoEpisode e;
    e.number = fields[0];
    e.terminated = fields[2] != 0;
    e.truncated = fields[3] != 0;
    e.outcome = static_cast<sim::Outcome>(fields[4]);
    const size_t states = static_cast<size_t>(t) + 1;
    // What the episode declares must be in the file before any of it is
    // allocated (a 100-byte file cannot ask for gigabytes).
    const uint64_t declared =
        sizeof(float) * (states * (static_cast<size_t>(s.h) * s.d + s.g + s.links) +
                         static_cast<size_t>(t) * s.h * 4);
    const std::streamoff at = in.tellg();
    if (at < 0 || declared > file_bytes - static_cast<uint64_t>(at)) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": truncated at episode ", i, " of ",
                                                     episodes, " (it declares ", declared,
                                                     " bytes, the file holds fewer)"));
    }
    if (!ReadArray(in, states * s.h * s.d, &e.observation) ||
        !ReadArray(in, states * s.g, &e.global_state) ||
        !ReadArray(in, states * s.links, &e.information_age) ||
        !ReadArray(in, static_cast<size_t>(t) * s.h * 3, &e.action) ||
        !ReadArray(in, static_cast<size_t>(t) * s.h, &e.reward)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": truncated at episode ", i, " of ", episodes));
    }
    demos.episodes.push_back(std::move(e));
  }
  if (in.peek() != std::char_traits<char>::eof()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": trailing bytes after the last episode"));
  }
  if (demos.rows() != rows) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the header says ", rows, " rows but the file holds ", demos.rows()));
  }
  return demos;
}

absl::Status CheckDemosMatch(const DemoSet& demos, const sim::EnvSpec& spec) {
  const std::string difference = sim::SpecDifference(demos.header.spec, spec, {"episode.jitter"});
  if (difference.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("demos: ", difference));
}

}  // namespace auvhunt::learner
