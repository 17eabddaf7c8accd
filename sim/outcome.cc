#include "sim/outcome.h"

namespace auvhunt::sim {

const char* OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kNone:
      return "running";
    case Outcome::kCapture:
      return "capture";
    case Outcome::kObstacleCollision:
      return "obstacle_collision";
    case Outcome::kHunterCollision:
      return "hunter_collision";
    case Outcome::kOutOfBounds:
      return "out_of_bounds";
    case Outcome::kEvaderEscape:
      return "evader_escape";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

std::optional<Outcome> OutcomeFromName(const std::string& name) {
  for (int i = 0; i < kNumOutcomes; ++i) {
    if (name == OutcomeName(static_cast<Outcome>(i))) return static_cast<Outcome>(i);
  }
  return std::nullopt;
}

int OutcomePriority(Outcome outcome) {
  switch (outcome) {
    case Outcome::kObstacleCollision:
      return 0;
    case Outcome::kHunterCollision:
      return 1;
    case Outcome::kOutOfBounds:
      return 2;
    case Outcome::kCapture:
      return 3;
    case Outcome::kEvaderEscape:
      return 4;
    case Outcome::kTimeout:
      return 5;
    case Outcome::kNone:
      return 6;
  }
  return 6;
}

}  // namespace auvhunt::sim
