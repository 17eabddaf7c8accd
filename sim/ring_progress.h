// The scripted hunters' memory of how far their ring has closed, made an
// observation variant (EpisodeConfig::ring_progress). Each hunter's progress
// is stepped on its own observations exactly as ScriptedPolicy (default
// RingPursuitConfig) steps it: it closes while every hunter of the team it
// reads holds its slot and opens again while one does not, until committed.
// So the number a hunter observes is what the scripted hunter would remember
// after the same observations, and a memoryless actor can see it.
#ifndef AUVHUNT_SIM_RING_PROGRESS_H_
#define AUVHUNT_SIM_RING_PROGRESS_H_

#include <vector>

#include "sim/env_config.h"
#include "sim/observation_codec.h"
#include "sim/ring_pursuit.h"

namespace auvhunt::sim {

class RingProgressFilter {
 public:
  // For the hunters of episodes of `spec`; every hunter starts gathering (0).
  explicit RingProgressFilter(const EnvSpec& spec);

  // Back to gathering for every hunter (a new episode).
  void Reset();
  // Steps hunter `hunter`'s progress on its observation `view` (collaborators
  // as last heard of) and returns it, in [0, 1].
  double Step(int hunter, const ObservationView& view);
  // Hunter `hunter`'s progress after its last Step.
  double progress(int hunter) const { return progress_[hunter]; }

 private:
  RingPursuit pursuit_;
  std::vector<double> progress_;  // per hunter
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_RING_PROGRESS_H_
