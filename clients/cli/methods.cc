#include "clients/cli/methods.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"
#include "sim/policy_names.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

constexpr char kV2Ablations[] = "scripted-v2-without-";

bool OfKind(const MethodInfo& m, const std::vector<MethodKind>& kinds) {
  for (MethodKind k : kinds) {
    if (m.kind == k) return true;
  }
  return false;
}

// The methods of `kinds` as help lists them: the v2 ablations folded into
// one "scripted-v2-without-PART" entry naming the parts.
std::vector<std::pair<std::string, std::string>> Listed(const std::vector<MethodKind>& kinds) {
  std::vector<std::pair<std::string, std::string>> listed;
  std::vector<std::string> parts;
  for (const MethodInfo& m : Methods()) {
    if (!OfKind(m, kinds)) continue;
    if (m.name.rfind(kV2Ablations, 0) == 0) {
      if (parts.empty()) listed.emplace_back("scripted-v2-without-PART", "");
      parts.push_back(m.name.substr(sizeof(kV2Ablations) - 1));
      listed.back().second = absl::StrCat("ablations, PART: ", absl::StrJoin(parts, ", "));
      continue;
    }
    listed.emplace_back(m.name, m.summary);
  }
  return listed;
}

}  // namespace

std::vector<MethodInfo> Methods() {
  std::vector<MethodInfo> methods;
  for (const sim::ScriptedVariantInfo& v : sim::ScriptedVariants()) {
    methods.push_back({v.name, MethodKind::kScripted, v.summary});
  }
  methods.front().summary += "; 99.2 % frozen on training, RESULTS.md";
  methods.push_back(
      {"ompl-v2", MethodKind::kPlanner, "the OMPL planner hunters on scripted-v2's ring"});
  methods.push_back({"ompl-v1", MethodKind::kPlanner,
                     "the OMPL planner hunters on scripted-v1's ring; earlier name: ompl"});
  methods.push_back({"random", MethodKind::kRandom, "uniform random actions"});
  methods.push_back({"learned", MethodKind::kLearned, "trained actors, from --checkpoint"});
  return methods;
}

absl::StatusOr<MethodKind> MethodOfKinds(const std::string& name,
                                         const std::vector<MethodKind>& kinds,
                                         const std::string& flag, const std::string& extra) {
  const std::string canonical = sim::CanonicalPolicyName(name);
  for (const MethodInfo& m : Methods()) {
    if (m.name == canonical && OfKind(m, kinds)) return m.kind;
  }
  return UnknownMethod(flag, name, kinds, extra);
}

std::string MethodHelp(const std::vector<MethodKind>& kinds) {
  std::vector<std::string> entries;
  for (const auto& [name, summary] : Listed(kinds)) {
    entries.push_back(summary.empty() ? name : absl::StrCat(name, " (", summary, ")"));
  }
  return absl::StrJoin(entries, " | ");
}

absl::Status UnknownMethod(const std::string& flag, const std::string& name,
                           const std::vector<MethodKind>& kinds, const std::string& extra) {
  std::vector<std::string> names;
  for (const auto& entry : Listed(kinds)) names.push_back(entry.first);
  return absl::InvalidArgumentError(absl::StrCat(flag, ": unknown \"", name, "\" (",
                                                 absl::StrJoin(names, ", "),
                                                 extra.empty() ? "" : ", ", extra, ")"));
}

absl::StatusOr<std::unique_ptr<sim::Policy>> MakePolicy(const std::string& name,
                                                        const EnvStack& stack,
                                                        const MethodOptions& options,
                                                        planning::PlannerPolicy** planner) {
  ASSIGN_OR_RETURN(const MethodKind kind,
                   MethodOfKinds(name,
                                 {MethodKind::kScripted, MethodKind::kPlanner, MethodKind::kRandom,
                                  MethodKind::kLearned},
                                 "--policy"));
  const sim::EnvSpec& spec = stack.batch->spec();
  switch (kind) {
    case MethodKind::kScripted: {
      ASSIGN_OR_RETURN(auto config, sim::ScriptedVariant(name, stack.layout.capture));
      return std::make_unique<sim::ScriptedPolicy>(spec, config);
    }
    case MethodKind::kPlanner: {
      ASSIGN_OR_RETURN(const planning::PlannerPolicyConfig pc,
                       planning::PlannerVariant(name, options.planner));
      // The static map is read locally, also when the episodes run on a server.
      std::vector<const geometry::World*> maps;
      for (const auto& w : stack.worlds) maps.push_back(w.get());
      auto owned =
          std::make_unique<planning::PlannerPolicy>(spec, std::move(maps), stack.layout_offset, pc);
      if (planner != nullptr) *planner = owned.get();
      return owned;
    }
    case MethodKind::kRandom:
      return std::make_unique<sim::RandomPolicy>(spec, options.seed);
    case MethodKind::kLearned:
      if (options.actors == nullptr) {
        return absl::InvalidArgumentError("--policy learned: needs --checkpoint");
      }
      RETURN_IF_ERROR(CheckActorsServe(*options.actors, stack));
      return std::make_unique<learner::LearnedPolicy>(options.actors->actor);
  }
  return absl::InternalError("unreachable");
}

}  // namespace auvhunt::cli
