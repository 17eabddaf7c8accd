// The training algorithms by name, as a closed set: every place that acts on
// the algorithm switches over Learner (no default), so an algorithm added here
// fails to compile where it is not handled (-Werror=switch). Torch-free: the
// learner service checks requests with it.
#ifndef AUVHUNT_LEARNER_ALGORITHM_H_
#define AUVHUNT_LEARNER_ALGORITHM_H_

#include <string>

#include "absl/status/statusor.h"

namespace auvhunt::learner {

// What `train --algo` names (docs/learner.md).
enum class Algorithm {
  kSac,        // SAC, collaborators with the acoustic delay (the paper's vanilla SAC)
  kSacOracle,  // SAC trained with L = 0 on a lossless channel (the upper bound)
  kS4ac,       // SAC with the ssig predictor in the slot (the paper's S4AC)
  kMaddpg,     // MADDPG
  kMappo,      // PPO for the team with a centralised value (on-policy)
};

// The learner an algorithm trains: what its checkpoints hold.
enum class Learner { kSac, kMaddpg, kMappo };

// Every algorithm, in the order of the help texts.
inline constexpr Algorithm kAlgorithms[] = {Algorithm::kSac, Algorithm::kSacOracle,
                                            Algorithm::kS4ac, Algorithm::kMaddpg,
                                            Algorithm::kMappo};

// "sac", "sac-oracle", "s4ac", "maddpg", "mappo".
const char* AlgorithmName(Algorithm algorithm);
// INVALID_ARGUMENT `unknown "X" (sac, sac-oracle, s4ac, maddpg, mappo)`; the
// caller puts its field in front.
absl::StatusOr<Algorithm> ParseAlgorithm(const std::string& name);
// The names joined by `separator`: "sac, sac-oracle, s4ac, maddpg, mappo".
std::string AlgorithmNames(const char* separator = ", ");

Learner LearnerOf(Algorithm algorithm);
// "sac", "maddpg", "mappo": the checkpoints' `learner` field.
const char* LearnerName(Learner learner);
// True for the on-policy learners (TrainOnPolicy).
bool IsOnPolicy(Algorithm algorithm);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_ALGORITHM_H_
