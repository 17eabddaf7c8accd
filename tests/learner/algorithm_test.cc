// The algorithms are a closed set named one way: every name parses back to
// its algorithm, an unknown name is refused with the list, and each algorithm
// trains the learner its checkpoints say.
#include "learner/algorithm.h"

#include <gtest/gtest.h>

namespace auvhunt::learner {
namespace {

TEST(AlgorithmTest, EveryNameParsesBackAndAnUnknownOneIsRefusedWithTheList) {
  for (Algorithm a : kAlgorithms) {
    auto back = ParseAlgorithm(AlgorithmName(a));
    ASSERT_TRUE(back.ok()) << AlgorithmName(a);
    EXPECT_EQ(*back, a);
  }
  EXPECT_EQ(AlgorithmNames(), "sac, sac-oracle, s4ac, maddpg, mappo");
  auto unknown = ParseAlgorithm("ppo");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(unknown.status().message(), "unknown \"ppo\" (sac, sac-oracle, s4ac, maddpg, mappo)");
  EXPECT_FALSE(ParseAlgorithm("").ok());
  EXPECT_FALSE(ParseAlgorithm("SAC").ok());
}

TEST(AlgorithmTest, EachAlgorithmTrainsItsLearner) {
  EXPECT_EQ(LearnerOf(Algorithm::kSac), Learner::kSac);
  EXPECT_EQ(LearnerOf(Algorithm::kSacOracle), Learner::kSac);
  EXPECT_EQ(LearnerOf(Algorithm::kS4ac), Learner::kSac);
  EXPECT_EQ(LearnerOf(Algorithm::kMaddpg), Learner::kMaddpg);
  EXPECT_EQ(LearnerOf(Algorithm::kMappo), Learner::kMappo);
  EXPECT_STREQ(LearnerName(LearnerOf(Algorithm::kS4ac)), "sac");
  int on_policy = 0;
  for (Algorithm a : kAlgorithms) on_policy += IsOnPolicy(a);
  EXPECT_EQ(on_policy, 1);
  EXPECT_TRUE(IsOnPolicy(Algorithm::kMappo));
}

}  // namespace
}  // namespace auvhunt::learner
