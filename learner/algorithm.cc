#include "learner/algorithm.h"

#include <iterator>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace auvhunt::learner {

const char* AlgorithmName(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kSac:
      return "sac";
    case Algorithm::kSacOracle:
      return "sac-oracle";
    case Algorithm::kS4ac:
      return "s4ac";
    case Algorithm::kMaddpg:
      return "maddpg";
    case Algorithm::kMappo:
      return "mappo";
  }
  return "sac";
}

absl::StatusOr<Algorithm> ParseAlgorithm(const std::string& name) {
  for (Algorithm a : kAlgorithms) {
    if (name == AlgorithmName(a)) return a;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown \"", name, "\" (", AlgorithmNames(), ")"));
}

std::string AlgorithmNames(const char* separator) {
  return absl::StrJoin(std::begin(kAlgorithms), std::end(kAlgorithms), separator,
                       [](std::string* out, Algorithm a) { out->append(AlgorithmName(a)); });
}

Learner LearnerOf(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kSac:
    case Algorithm::kSacOracle:
    case Algorithm::kS4ac:
      return Learner::kSac;
    case Algorithm::kMaddpg:
      return Learner::kMaddpg;
    case Algorithm::kMappo:
      return Learner::kMappo;
  }
  return Learner::kSac;
}

const char* LearnerName(Learner learner) {
  switch (learner) {
    case Learner::kSac:
      return "sac";
    case Learner::kMaddpg:
      return "maddpg";
    case Learner::kMappo:
      return "mappo";
  }
  return "sac";
}

bool IsOnPolicy(Algorithm algorithm) {
  switch (LearnerOf(algorithm)) {
    case Learner::kSac:
    case Learner::kMaddpg:
      return false;
    case Learner::kMappo:
      return true;
  }
  return false;
}

}  // namespace auvhunt::learner
