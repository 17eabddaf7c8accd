// Policies that act on batched observations: the interface shared by the
// scripted reference, random actions, planners and learned actors.
#ifndef AUVHUNT_SIM_POLICY_H_
#define AUVHUNT_SIM_POLICY_H_

#include <cstdint>
#include <random>
#include <vector>

#include "sim/batched_env.h"

namespace auvhunt::sim {

class Policy {
 public:
  virtual ~Policy() = default;
  // Fills `actions` ([N][H][3] in [−1, 1]) for the batch state `step` (the
  // output of the last Reset or Step). A change of step.episode[k] means env
  // k started a new episode.
  virtual void Act(const BatchStep& step, std::vector<float>* actions) = 0;
};

// Uniform random actions in [−1, 1]³, seeded.
class RandomPolicy : public Policy {
 public:
  RandomPolicy(const EnvSpec& spec, uint64_t seed) : spec_(spec), rng_(seed) {}
  void Act(const BatchStep& step, std::vector<float>* actions) override {
    const size_t n = step.episode.size() * spec_.num_hunters * 3;
    actions->resize(n);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (auto& a : *actions) a = u(rng_);
  }

 private:
  EnvSpec spec_;
  std::mt19937_64 rng_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_POLICY_H_
