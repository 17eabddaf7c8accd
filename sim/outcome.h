// How an episode ended (docs/model.md#capture-rule-and-termination), with the
// names used in files and JSON.
#ifndef AUVHUNT_SIM_OUTCOME_H_
#define AUVHUNT_SIM_OUTCOME_H_

#include <optional>
#include <string>

namespace auvhunt::sim {

enum class Outcome {
  kNone = 0,  // still running
  kCapture,
  kObstacleCollision,
  kHunterCollision,
  kOutOfBounds,
  kEvaderEscape,
  kTimeout,
};

inline constexpr int kNumOutcomes = 7;

// "capture", "obstacle_collision", ... ("running" for kNone).
const char* OutcomeName(Outcome outcome);
// The outcome of a name, or nullopt.
std::optional<Outcome> OutcomeFromName(const std::string& name);

// Precedence of simultaneous outcomes (lower wins): obstacle_collision >
// hunter_collision > out_of_bounds > capture > evader_escape > timeout.
int OutcomePriority(Outcome outcome);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_OUTCOME_H_
