// DAgger (imitation with expert relabelling, Ross et al. 2011): an expert
// policy is called on every observation of the learner's own training
// episodes, so its memory of each episode stays current, and its action
// (clipped like a demo's) labels that row. Torch-free.
#ifndef AUVHUNT_LEARNER_DAGGER_H_
#define AUVHUNT_LEARNER_DAGGER_H_

#include <memory>
#include <string>
#include <vector>

#include "sim/batched_env.h"
#include "sim/policy.h"

namespace auvhunt::learner {

// Imitation (the default): the replay stores the label in place of the
// executed action, the actors imitate it on those rows (and on the demos'
// share of each minibatch), the critics and the temperature are not trained,
// and the learner acts from the first step (no random warm-up). With `sac`,
// see below. Evaluations and fine-tuning never call the expert.
struct DaggerConfig {
  std::shared_ptr<sim::Policy> expert;  // null = no DAgger
  std::string expert_name;              // recorded in checkpoints and results ("" = none)
  // The imitation loss: true = SacAgent::ImitationUpdate (squared error of
  // tanh(mean), likelihood for the spread), false = SacAgent::PretrainActor's
  // likelihood of the label alone.
  bool squared_error = true;
  // The learner: false = imitation only (above); true = SAC, whose critics
  // learn from the executed actions while the labels (kept beside them) are
  // the target of the Q-filtered cloning term on every row, weighted by
  // demos.bc_weight (annealed over demos.bc_anneal_episodes), with warm-up.
  bool sac = false;
  bool active() const { return expert != nullptr; }
};

// The expert's labels for the batch state `step` ([N][H][3]), each clipped
// to ±kDemoActionLimit as a demonstration's actions are. Call it once per
// step, in order: the expert keeps a memory of each episode.
void DaggerLabels(const DaggerConfig& dagger, const sim::BatchStep& step,
                  std::vector<float>* labels);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_DAGGER_H_
