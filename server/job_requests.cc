#include "server/job_requests.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "clients/cli/episode_flags.h"
#include "clients/cli/train_flags.h"
#include "common/short_text.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/algorithm.h"
#include "learner/demo_file.h"
#include "sim/episode.h"

namespace auvhunt::server {
namespace fs = std::filesystem;
namespace {

// Every flag of `auvhunt train` is in one of these two lists, and a new flag
// is refused by the service until it is entered in one
// (LearnerServiceTest.EveryTrainFlagIsTakenOrRefusedByName checks both
// against `train --help`).
//
// Refused through `options`: the service's own, those set by a field of
// StartRunRequest, and those naming server paths or opening connections.
const char* const kRefusedOptions[] = {
    "out", "resume", "check", "server", "layouts", "scenario", "algo", "preset", "seed", "episodes",
    "demos", "tls-ca", "tls-cert", "tls-key", "quiet", "q", "help", "h", "auth-token-file",
    "overwrite", "run-spec", "print-run-spec",
    // Data-parallel ranks: `workers` is the request's field; the others open
    // connections (docs/distributed.md).
    "workers", "rank", "world-size", "rendezvous", "rendezvous-token-file", "rendezvous-tls-cert",
    "rendezvous-tls-key", "rendezvous-tls-ca", "gloo-host", "insecure", "store-timeout",
    "collective-timeout"};
// Taken through `options` (`curriculum` only as "capture" or an uploaded
// ladder's name, never a path).
const char* const kTakenOptions[] = {"actor-input-norm",
                                     "backend",
                                     "batch-size",
                                     "bc-anneal-episodes",
                                     "bc-weight",
                                     "checkpoint-every-steps",
                                     "clip",
                                     "critic",
                                     "critic-layer-norm",
                                     "curriculum",
                                     "dagger",
                                     "dagger-learner",
                                     "dagger-loss",
                                     "delay",
                                     "delay-warmup",
                                     "demo-fraction",
                                     "entropy-coef",
                                     "env-steps",
                                     "envs",
                                     "evader-velocity",
                                     "eval-episodes",
                                     "eval-every",
                                     "eval-every-steps",
                                     "extra-latency",
                                     "guide",
                                     "guide-steps",
                                     "hidden",
                                     "initial-alpha",
                                     "leave-out",
                                     "loss",
                                     "lr",
                                     "max-minutes",
                                     "minibatches",
                                     "networks",
                                     "no-entropy-backup",
                                     "noise",
                                     "noise-decay",
                                     "noise-end",
                                     "ppo-epochs",
                                     "predictor",
                                     "pretrain-actor-steps",
                                     "pretrain-critic-steps",
                                     "relative-bearing",
                                     "residual",
                                     "residual-scale",
                                     "reward",
                                     "ring-gaps",
                                     "ring-progress",
                                     "rollout-steps",
                                     "target-entropy",
                                     "team-potential",
                                     "update-period",
                                     "updates-per-step",
                                     "warmup"};

// The field of StartRunRequest a train flag comes from.
std::string FieldOfFlag(const std::string& flag) {
  if (flag == "algo") return "algorithm";
  if (flag == "scenario") return "scenario";
  if (flag == "preset" || flag == "seed" || flag == "episodes" || flag == "demos") return flag;
  return absl::StrCat("options[", flag, "]");
}

bool IsPlainName(const std::string& s, bool dots) {
  if (s.empty() || s.size() > 128) return false;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ||
                    (dots && c == '.') || c == ':';
    if (!ok) return false;
  }
  return s != "." && s != ".." && !absl::StrContains(s, "..");
}

// The longest option value a request may give.
constexpr size_t kMaxOptionValue = 4096;

// Appends `options` as flags (sorted by name; "" = a flag without a value)
// after refusing the names kRefusedOptions holds and, for `train`
// (`train_flags`), any name kTakenOptions does not.
absl::Status AppendOptions(const google::protobuf::Map<std::string, std::string>& given,
                           bool train_flags, std::vector<std::string>* args) {
  std::map<std::string, std::string> options(given.begin(), given.end());
  for (const auto& [name, value] : options) {
    const std::string field = absl::StrCat("options[", ShortText(name), "]");
    bool plain = !name.empty() && name[0] != '-';
    for (char c : name) {
      plain &= std::islower(static_cast<unsigned char>(c)) || std::isdigit(c) || c == '-';
    }
    if (!plain) return absl::InvalidArgumentError(absl::StrCat(field, ": not a flag name"));
    if (value.size() > kMaxOptionValue) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": over ", kMaxOptionValue, " characters"));
    }
    for (const char* refused : kRefusedOptions) {
      if (name == refused) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": not an option here (",
                                                       FieldOfFlag(name) == field
                                                           ? "the service sets it"
                                                           : "use the field " + FieldOfFlag(name),
                                                       ")"));
      }
    }
    bool taken = !train_flags;
    for (const char* t : kTakenOptions) taken |= name == t;
    if (!taken) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": not a flag of `auvhunt train` the service takes"));
    }
    args->push_back("--" + name);
    if (!value.empty()) args->push_back(value);
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<std::string> RefusedTrainOptions() {
  return {std::begin(kRefusedOptions), std::end(kRefusedOptions)};
}
std::vector<std::string> TakenTrainOptions() {
  return {std::begin(kTakenOptions), std::end(kTakenOptions)};
}

// INVALID_ARGUMENT / NOT_FOUND naming `field` unless `name` is a shipped
// scenario or a gen:SEED:COUNT set (a set's numbers are checked by the job).
absl::Status CheckScenarioName(const std::string& field, const std::string& name) {
  if (!IsPlainName(name, /*dots=*/false)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": \"", ShortText(name),
                     "\" is not a scenario name or gen:SEED:COUNT (server paths are refused)"));
  }
  if (geometry::IsGeneratedSetName(name)) return absl::OkStatus();
  auto layout = geometry::LoadScenario(name);
  if (!layout.ok()) {
    return absl::Status(layout.status().code(),
                        absl::StrCat(field, ": ", layout.status().message()));
  }
  return absl::OkStatus();
}

// The last line of `path` that says what went wrong: an "auvhunt CMD: " line
// without its prefix, else the first line of a CLI parse error, else "".
std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool IsDemoFileName(const std::string& name) {
  bool plain = !name.empty() && name.size() <= 128 && name[0] != '.';
  for (char c : name) {
    plain &= std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  }
  return plain;
}

absl::StatusOr<runs::RunSpec> RequestRunSpec(const v1::StartRunRequest& r,
                                             const std::string& demos_dir) {
  const std::pair<const char*, bool> others[] = {{"algorithm", !r.algorithm().empty()},
                                                 {"scenario", !r.scenario().empty()},
                                                 {"layout_json", !r.layout_json().empty()},
                                                 {"preset", !r.preset().empty()},
                                                 {"seed", r.seed() != 0},
                                                 {"episodes", r.episodes() != 0},
                                                 {"demos", !r.demos().empty()},
                                                 {"options", !r.options().empty()}};
  for (const auto& [field, given] : others) {
    if (given) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": not with run_spec_json (the spec holds the whole run)"));
    }
  }
  constexpr size_t kMaxSpecBytes = 1 << 20;
  if (r.run_spec_json().size() > kMaxSpecBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("run_spec_json: over ", kMaxSpecBytes, " bytes"));
  }
  auto named = [](const absl::Status& s) {
    return absl::Status(s.code(), absl::StrCat("run_spec_json.", s.message()));
  };
  auto spec = runs::RunSpecFromJson(r.run_spec_json());
  if (!spec.ok()) {
    // Its own "run_spec: ..." errors are about the whole document.
    const std::string message(spec.status().message());
    if (message.rfind("run_spec: ", 0) == 0) {
      return absl::InvalidArgumentError(absl::StrCat("run_spec_json: ", message.substr(10)));
    }
    return named(spec.status());
  }
  if (absl::Status s = spec->Validate(); !s.ok()) return named(s);
  if (absl::Status s = CheckScenarioName("scenario", spec->scenario); !s.ok()) return named(s);
  std::string& demos = spec->stack.demos;
  if (!demos.empty()) {
    if (!IsPlainName(demos, true)) {
      return absl::InvalidArgumentError(
          "run_spec_json.stack.demos: a name given to UploadDemos, not a path");
    }
    const std::string path = demos_dir + "/" + demos;
    if (!fs::is_regular_file(path)) {
      return absl::NotFoundError(absl::StrCat("run_spec_json.stack.demos: no demo file \"", demos,
                                              "\" (UploadDemos it first)"));
    }
    demos = path;
  }
  return spec;
}

absl::StatusOr<std::vector<std::string>> DemosArgs(const v1::RecordDemosRequest& r,
                                                   const std::string& out_path) {
  if (!IsDemoFileName(r.name())) {
    return absl::InvalidArgumentError("name: a file name of [A-Za-z0-9._-], not starting with '.'");
  }
  const std::string policy = r.policy().empty() ? "scripted-v2" : r.policy();
  if (!IsPlainName(policy, false)) return absl::InvalidArgumentError("policy: not a name");
  const std::string scenario = r.scenario().empty() ? "training" : r.scenario();
  RETURN_IF_ERROR(CheckScenarioName("scenario", scenario));
  if (r.episodes() < 0 || r.episodes() > 100000) {
    return absl::InvalidArgumentError("episodes: must be in [0, 100000] (0 = 200)");
  }
  std::vector<std::string> args = {"demos",
                                   "--policy",
                                   policy,
                                   "--scenario",
                                   scenario,
                                   "--episodes",
                                   std::to_string(r.episodes() == 0 ? 200 : r.episodes())};
  for (const auto& [name, value] : r.options()) {
    if (name == "policy" || name == "name" || name == "predictor-from") {
      return absl::InvalidArgumentError(
          absl::StrCat("options[", ShortText(name), "]: not an option here (",
                       name == "predictor-from" ? "a server path" : "use the field " + name, ")"));
    }
  }
  RETURN_IF_ERROR(AppendOptions(r.options(), /*train_flags=*/false, &args));
  args.insert(args.end(), {"--out", out_path});
  return args;
}

std::string ErrorLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, found, first;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (first.empty()) first = line;
    if (line.rfind("auvhunt ", 0) == 0) {
      const auto colon = line.find(": ");
      if (colon != std::string::npos) found = line.substr(colon + 2);
    }
  }
  return found.empty() ? first : found;
}

// A `--flag: message` error of the train command, as one about the field the
// flag came from.
std::string AsFieldError(const std::string& message) {
  // CLI11's words for unknown flags: "The following argument(s) was / were
  // not expected: [VALUE] --FLAG ...".
  if (message.rfind("The following argument", 0) == 0) {
    const auto dashes = message.find(" --");
    if (dashes != std::string::npos) {
      const auto end = message.find(' ', dashes + 3);
      return absl::StrCat("options[", message.substr(dashes + 3, end - dashes - 3),
                          "]: not a flag of auvhunt train");
    }
  }
  if (message.rfind("--", 0) == 0) {
    const auto colon = message.find(':');
    if (colon != std::string::npos) {
      return absl::StrCat(FieldOfFlag(message.substr(2, colon - 2)), message.substr(colon));
    }
  }
  return message;
}

// The train flags of a request (without --out), validated for what the
// service owns; `demos_dir` holds the uploaded demo files.
absl::StatusOr<std::vector<std::string>> TrainArgs(const v1::StartRunRequest& r,
                                                   const std::string& scenario_arg,
                                                   const std::string& demos_dir,
                                                   const std::string& curricula_dir) {
  std::vector<std::string> args = {"train"};
  const std::string algo = r.algorithm().empty() ? "sac" : r.algorithm();
  if (auto known = learner::ParseAlgorithm(algo); !known.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("algorithm: ", known.status().message()));
  }
  args.insert(args.end(), {"--algo", algo, "--scenario", scenario_arg});
  if (!r.preset().empty()) {
    if (!IsPlainName(r.preset(), false)) return absl::InvalidArgumentError("preset: not a name");
    args.insert(args.end(), {"--preset", r.preset()});
  }
  args.insert(args.end(), {"--seed", std::to_string(r.seed() == 0 ? 1 : r.seed())});
  if (r.episodes() < 0) return absl::InvalidArgumentError("episodes: must be >= 0");
  if (r.episodes() > 0) args.insert(args.end(), {"--episodes", std::to_string(r.episodes())});
  if (!r.demos().empty()) {
    if (!IsPlainName(r.demos(), true)) {
      return absl::InvalidArgumentError("demos: a name given to UploadDemos, not a path");
    }
    const std::string path = demos_dir + "/" + r.demos();
    if (!fs::is_regular_file(path)) {
      return absl::NotFoundError(
          absl::StrCat("demos: no demo file \"", r.demos(), "\" (UploadDemos it first)"));
    }
    args.insert(args.end(), {"--demos", path});
  }
  google::protobuf::Map<std::string, std::string> options = r.options();
  if (auto it = options.find("curriculum"); it != options.end()) {
    const std::string ladder = it->second;
    options.erase(it);
    if (ladder == "capture") {
      args.insert(args.end(), {"--curriculum", ladder});
    } else {
      if (!IsDemoFileName(ladder)) {
        return absl::InvalidArgumentError(
            "options[curriculum]: \"capture\" or the name of a ladder given to UploadCurriculum "
            "(never a server path)");
      }
      const std::string path = curricula_dir + "/" + ladder;
      if (!fs::is_regular_file(path)) {
        return absl::NotFoundError(absl::StrCat("options[curriculum]: no ladder \"", ladder,
                                                "\" (UploadCurriculum it first)"));
      }
      args.insert(args.end(), {"--curriculum", path});
    }
  }
  RETURN_IF_ERROR(AppendOptions(options, /*train_flags=*/true, &args));
  return args;
}

absl::StatusOr<runs::RunSpec> RequestFlagsRunSpec(const v1::StartRunRequest& request,
                                                  const std::string& demos_dir,
                                                  const std::string& curricula_dir, bool remote) {
  const std::string scenario = request.layout_json().empty() ? request.scenario() : "layout_json";
  ASSIGN_OR_RETURN(std::vector<std::string> args,
                   TrainArgs(request, scenario, demos_dir, curricula_dir));
  args.erase(args.begin());  // "train"
  auto spec = cli::RunSpecOfTrainArgs(args, remote);
  if (!spec.ok()) {
    return absl::Status(spec.status().code(),
                        ShortText(AsFieldError(std::string(spec.status().message())), 500));
  }
  return spec;
}

absl::Status CheckDemosFitRun(const runs::RunSpec& spec, const geometry::Layout& layout,
                              const std::string& field) {
  if (spec.stack.demos.empty()) return absl::OkStatus();
  ASSIGN_OR_RETURN(std::shared_ptr<const geometry::World> world, geometry::World::Build(layout));
  const sim::Episode episode(world, spec.episode);
  // Messages name the uploaded file, not its path on the server.
  const std::string name = fs::path(spec.stack.demos).filename().string();
  auto named = [&](const std::string& message) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", absl::StrReplaceAll(message, {{spec.stack.demos, name}})));
  };
  auto demos = learner::ReadDemos(spec.stack.demos);
  if (!demos.ok()) return named(std::string(demos.status().message()));
  if (absl::Status s = learner::CheckDemosMatch(*demos, episode.spec()); !s.ok()) {
    return named(absl::StrCat(name, ": ", cli::EpisodeFlags::WithFlag(std::string(s.message()))));
  }
  return absl::OkStatus();
}

double RunEtaSeconds(double work_s, double session_s, double wall_cap_s) {
  if (!(wall_cap_s > 0)) return work_s;
  return std::min(work_s, std::max(0.0, wall_cap_s - session_s));
}

}  // namespace auvhunt::server
